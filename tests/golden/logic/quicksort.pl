% Quicksort with partition, and with difference lists.
%?- qsort([3,1,4,1,5,9,2,6,5,3,5], S).
%?- qsort([], S).
%?- qsort([30,10,20], S).
%?- qsort_dl([27,74,17,33,94,18,46,83,65,2,32,53,28,85,99,47,28,82,6,11,55,29,39,81,90,37,10,0,66,51,7,21,85,27,31,63,75,4,95,99,11,28,61,74,18,92,40,53,59,8], S).
%?- qsort([2.5, 1, 2, -3, 0.5], S).

qsort([], []).
qsort([P|Xs], S) :-
    part(P, Xs, Small, Big),
    qsort(Small, S1), qsort(Big, S2),
    append(S1, [P|S2], S).

part(_, [], [], []).
part(P, [X|Xs], [X|S], B) :- X =< P, !, part(P, Xs, S, B).
part(P, [X|Xs], S, [X|B]) :- part(P, Xs, S, B).

qsort_dl(L, S) :- qs(L, S, []).
qs([], S, S).
qs([P|Xs], S, S0) :-
    part(P, Xs, Small, Big),
    qs(Small, S, [P|S1]),
    qs(Big, S1, S0).
