% Popper-style background knowledge
:- dynamic edge/2.
edge(a, b). edge(b, c).
path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).
succ(N, M) :- M is N + 1, N >= 0.
