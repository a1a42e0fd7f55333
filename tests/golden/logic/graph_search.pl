% Path search over a cyclic directed graph with a visited list (no tabling).
%?- path(a, e, P).
%?- path(a, a, P).
%?- findall(P, path(a, d, P), Ps), length(Ps, N).
%?- reachable(c, L).
%?- path(e, a, P).
%?- shortest(a, e, P).
%?- bfs(a, f, P).

edge(a, b). edge(a, c). edge(b, c). edge(b, d).
edge(c, a). edge(c, d). edge(d, e). edge(e, b). edge(d, f).

path(X, Y, P) :- path(X, Y, [X], Q), reverse(Q, P).
path(X, X, Vs, Vs).
path(X, Y, Vs, P) :- edge(X, Z), \+ memberchk(Z, Vs), path(Z, Y, [Z|Vs], P).

reachable(X, L) :- setof(Y, P^path(X, Y, P), L).

shortest(X, Y, P) :-
    findall(N-Q, (path(X, Y, Q), length(Q, N)), L),
    msort(L, [_-P|_]).

% Breadth-first search with a queue of reversed paths.
bfs(S, G, P) :- bfs_([[S]], G, [S], R), reverse(R, P).
bfs_([[G|T]|_], G, _, [G|T]) :- !.
bfs_([[N|T]|Q], G, Seen, P) :-
    findall([M,N|T], (edge(N, M), \+ memberchk(M, Seen)), Next),
    findall(M, member([M|_], Next), Ms),
    append(Seen, Ms, Seen1),
    append(Q, Next, Q1),
    bfs_(Q1, G, Seen1, P).
