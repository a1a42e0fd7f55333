% clpfd on integers: comparisons of bound terms and linear equations with a
% single unknown.
%?- X #= 3 + 4.
%?- 3 #= X + 1.
%?- 10 #= 2 * X.
%?- 7 #= 2 * X.
%?- Y = 5, X #= Y * 3 - 2.
%?- Y = 4, 20 #= X * Y.
%?- X #= 2 - 9.
%?- 0 #= X - 12.
%?- 3 #\= 4.
%?- 3 #\= 3.
%?- 2 #< 5.
%?- 5 #> 2.
%?- 5 #=< 5.
%?- 4 #>= 5.
%?- X = 3, X + 1 #= 4.
%?- celsius_f(100, F).
%?- celsius_f(C, 212).
%?- next_n(5, N).
%?- member(X, [1,2,3,4]), X * 2 #> 5.
%?- solve_total(Price).

:- use_module(library(clpfd)).

celsius_f(C, F) :- 5 * F #= 9 * C + 160.
next_n(X, Y) :- Y #= X + 1.
solve_total(P) :- 3 * P + 5 #= 50.
