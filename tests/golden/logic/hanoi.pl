% Towers of Hanoi: the move list for 3 discs, the move count for 10 and 16.
%?- hanoi(3, left, right, middle, Moves).
%?- hanoi(10, a, c, b, Ms), length(Ms, N).
%?- count_moves(16, N).
%?- hanoi(0, a, b, c, M).

hanoi(0, _, _, _, []) :- !.
hanoi(N, From, To, Via, Moves) :-
    N1 is N - 1,
    hanoi(N1, From, Via, To, M1),
    hanoi(N1, Via, To, From, M2),
    append(M1, [From-To|M2], Moves).

count_moves(0, 0) :- !.
count_moves(N, C) :- N1 is N - 1, count_moves(N1, C1), C is 2*C1 + 1.
