n(0).
n(X) :- n(Y), X is Y + 1.
:- n(X), X < 0.
