% Fibonacci: naive doubly recursive, accumulator version, and a list of values.
%?- fib(20, F).
%?- fib(0, F).
%?- fib_acc(80, F).
%?- findall(F, (between(0, 15, N), fib(N, F)), Fs).
%?- between(0, 20, N), fib(N, 55).

fib(0, 0).
fib(1, 1).
fib(N, F) :- integer(N), N > 1, N1 is N-1, N2 is N-2, fib(N1, F1), fib(N2, F2), F is F1+F2.

fib_acc(N, F) :- fib_acc(N, 0, 1, F).
fib_acc(0, A, _, A) :- !.
fib_acc(N, A, B, F) :- N1 is N - 1, C is A + B, fib_acc(N1, B, C, F).
