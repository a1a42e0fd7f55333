% Ackermann's function, small arguments.
%?- ack(0, 0, X).
%?- ack(1, 2, X).
%?- ack(2, 3, X).
%?- ack(3, 3, X).
%?- ack(3, 5, X).

ack(0, N, R) :- !, R is N + 1.
ack(M, 0, R) :- !, M1 is M - 1, ack(M1, 1, R).
ack(M, N, R) :- M1 is M - 1, N1 is N - 1, ack(M, N1, R1), ack(M1, R1, R).
