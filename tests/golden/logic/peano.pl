% Peano arithmetic with successor terms: multi-directional add/3, mult/3,
% comparisons, conversion to integers.
%?- add(s(s(0)), s(0), X).
%?- add(X, Y, s(s(0))).
%?- add(X, s(0), s(s(s(0)))).
%?- mult(s(s(0)), s(s(s(0))), X), to_int(X, N).
%?- less(s(0), s(s(0))).
%?- less(s(s(0)), s(0)).
%?- from_int(5, P).
%?- from_int(10, P), from_int(7, Q), add(P, Q, R), to_int(R, N).
%?- nat(X), to_int(X, N), N >= 3, !.
%?- findall(N, (between(0, 4, I), from_int(I, P), mult(P, P, Q), to_int(Q, N)), L).

nat(0).
nat(s(X)) :- nat(X).

add(0, Y, Y).
add(s(X), Y, s(Z)) :- add(X, Y, Z).

mult(0, _, 0).
mult(s(X), Y, Z) :- mult(X, Y, Z0), add(Y, Z0, Z).

less(0, s(_)).
less(s(X), s(Y)) :- less(X, Y).

to_int(0, 0).
to_int(s(X), N) :- to_int(X, N0), N is N0 + 1.

from_int(0, 0) :- !.
from_int(N, s(P)) :- N > 0, N1 is N - 1, from_int(N1, P).
