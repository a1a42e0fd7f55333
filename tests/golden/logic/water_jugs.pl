% State-space search: the 4/3-litre water jugs by iterative deepening, and the
% farmer/wolf/goat/cabbage river crossing by depth-first search with a
% visited list.
%?- jugs(Moves).
%?- length(Ms, N), N =< 8, jug_path(j(0,0), j(2,_), [j(0,0)], Ms), !.
%?- crossing(Plan), length(Plan, N).
%?- aggregate_all(count, crossing(_), N).

jugs(Moves) :- between(1, 10, N), length(Moves, N), jug_path(j(0,0), j(2,_), [j(0,0)], Moves), !.

jug_path(S, S, _, []).
jug_path(S, G, Seen, [M|Ms]) :-
    jug_move(S, M, S1), \+ memberchk(S1, Seen),
    jug_path(S1, G, [S1|Seen], Ms).

jug_move(j(_, B), fill_a, j(4, B)).
jug_move(j(A, _), fill_b, j(A, 3)).
jug_move(j(_, B), empty_a, j(0, B)).
jug_move(j(A, _), empty_b, j(A, 0)).
jug_move(j(A, B), pour_ab, j(A1, B1)) :- A > 0, B < 3, T is min(A, 3 - B), A1 is A - T, B1 is B + T.
jug_move(j(A, B), pour_ba, j(A1, B1)) :- B > 0, A < 4, T is min(B, 4 - A), A1 is A + T, B1 is B - T.

% State: s(Farmer, Wolf, Goat, Cabbage), each on bank w or e.
crossing(Plan) :- cross(s(w,w,w,w), s(e,e,e,e), [s(w,w,w,w)], Plan).

cross(S, S, _, []).
cross(S, G, Seen, [M|Ms]) :-
    step(S, M, S1), safe(S1), \+ memberchk(S1, Seen),
    cross(S1, G, [S1|Seen], Ms).

opp(w, e). opp(e, w).
step(s(F,W,G,C), alone, s(F1,W,G,C)) :- opp(F, F1).
step(s(F,F,G,C), wolf, s(F1,F1,G,C)) :- opp(F, F1).
step(s(F,W,F,C), goat, s(F1,W,F1,C)) :- opp(F, F1).
step(s(F,W,G,F), cabbage, s(F1,W,G,F1)) :- opp(F, F1).

safe(s(F,W,G,C)) :- ( W == G -> F == G ; true ), ( G == C -> F == G ; true ).
