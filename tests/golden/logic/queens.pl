% N-queens by permutation and safe-check: all solutions for 6, counts for 4..7.
%?- queens(6, Qs).
%?- queens(4, Qs).
%?- findall(Q, queens(7, Q), L), length(L, N), L = [First|_].
%?- queens(3, Qs).
%?- queens(8, Qs), !.

queens(N, Qs) :- numlist(1, N, Ns), permutation(Ns, Qs), safe(Qs).

safe([]).
safe([Q|Qs]) :- no_attack(Q, Qs, 1), safe(Qs).

no_attack(_, [], _).
no_attack(Q, [Q1|Qs], D) :-
    Q =\= Q1 + D, Q =\= Q1 - D,
    D1 is D + 1,
    no_attack(Q, Qs, D1).
