d(0, z) :- !.
d(N, f(T)) :- M is N - 1, d(M, T).
