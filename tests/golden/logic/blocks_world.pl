% A robot block-assembly world: blocks with material and colour, towers as
% lists (bottom first), sites on a 3x3 grid with 4-adjacency.
%?- block(B, wood, red).
%?- findall(B, colour(B, blue), Bs).
%?- stable_tower([b1, b2, b3]).
%?- stable_tower([b3, b1]).
%?- stable_tower(T), length(T, 3), all_wood(T).
%?- aggregate_all(count, (stable_tower(T), length(T, 3)), N).
%?- adjacent(s(1,1), S).
%?- adjacent(s(2,2), S).
%?- findall(S, site(S), Ss), length(Ss, N).
%?- reach(s(1,1), s(3,3), Path).
%?- free_site(S).
%?- plan_tower(s(1,3), [b1, b2], Plan).
%?- setof(M, B^C^block(B, M, C), Ms).
%?- setof(B, heavier(B, b4), Bs).
%?- tower_height([b1, b2, b3], H).
%?- findall(C-N, (member(C, [red, green, blue]), aggregate_all(count, colour(_, C), N)), L).

% block(Name, Material, Colour).
block(b1, wood, red).
block(b2, wood, green).
block(b3, metal, blue).
block(b4, plastic, red).
block(b5, wood, blue).
block(b6, metal, green).

colour(B, C) :- block(B, _, C).

weight(b1, 3). weight(b2, 2). weight(b3, 5).
weight(b4, 1). weight(b5, 2). weight(b6, 4).
height(b1, 2). height(b2, 1). height(b3, 2).
height(b4, 1). height(b5, 1). height(b6, 3).

heavier(A, B) :- weight(A, WA), weight(B, WB), WA > WB.

% A tower (bottom first) is stable when no block sits on a lighter one and
% no block appears twice; plastic only on top.
stable_tower(T) :- tower(T, []).
tower([B], Used) :- block(B, _, _), \+ memberchk(B, Used).
tower([A, B|T], Used) :-
    block(A, MA, _), MA \== plastic, \+ memberchk(A, Used),
    tower([B|T], [A|Used]),
    weight(A, WA), weight(B, WB), WA >= WB.

all_wood([]).
all_wood([B|Bs]) :- block(B, wood, _), all_wood(Bs).

tower_height([], 0).
tower_height([B|Bs], H) :- height(B, H0), tower_height(Bs, H1), H is H0 + H1.

site(s(X, Y)) :- between(1, 3, X), between(1, 3, Y).

adjacent(s(X, Y), s(X1, Y)) :- ( X1 is X - 1 ; X1 is X + 1 ), X1 >= 1, X1 =< 3.
adjacent(s(X, Y), s(X, Y1)) :- ( Y1 is Y - 1 ; Y1 is Y + 1 ), Y1 >= 1, Y1 =< 3.

occupied(s(2, 2)). occupied(s(1, 2)).
free_site(S) :- site(S), \+ occupied(S).

% Shortest path over free sites, by iterative deepening on the path length.
reach(From, To, Path) :-
    between(0, 9, N), length(Moves, N),
    walk(From, To, [From], Moves, Path), !.
walk(To, To, Visited, [], Path) :- reverse(Visited, Path).
walk(From, To, Visited, [_|Ms], Path) :-
    adjacent(From, Next), free_site(Next), \+ memberchk(Next, Visited),
    walk(Next, To, [Next|Visited], Ms, Path).

plan_tower(Site, Blocks, Plan) :-
    free_site(Site), stable_tower(Blocks),
    findall(place(B, Site, Level), nth1(Level, Blocks, B), Plan).
