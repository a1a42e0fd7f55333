% Unification and comparison: = \= == \== @< @> @=< @>=, partial structures,
% shared variables.
%?- f(X, b) = f(a, Y).
%?- f(X, X) = f(a, b).
%?- f(X, X) = f(Y, a).
%?- [H|T] = [1, 2, 3].
%?- [A, B | C] = [x].
%?- g(A, B, C) = g(B, C, done).
%?- a \= b.
%?- a \= a.
%?- f(X) \= f(1).
%?- X == Y.
%?- X == X.
%?- X = Y, X == Y.
%?- f(a) \== f(b).
%?- a @< b.
%?- b @< a.
%?- 1 @< a.
%?- f(a) @> a.
%?- f(a, b) @> g(a).
%?- 2 @=< 2.
%?- abc @>= abd.
%?- X @< 1.
%?- point(1, 2) = point(X, Y), Z is X + Y.
%?- t(X, Y, Z) = t(Y, Z, 1).
%?- L = [_, _, _], L = [a|R], R = [_, c].
%?- f(A, g(B, A)) = f(h(C), g(x, h(y))).
%?- 'abc' = abc.
%?- 1 = 1.0.
%?- '1' = 1.
%?- [a, b] = [X|Y].
%?- {X} = {a, b}.
%?- (A, B) = (1, 2, 3).
%?- A - B = 1 - 2 - 3.
