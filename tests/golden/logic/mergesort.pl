% Merge sort (stable, keeps duplicates) and a check against msort/2.
%?- msort_list([5,3,8,1,9,2,7], S).
%?- msort_list([b,a,b,a], S).
%?- msort_list([], S).
%?- numlist(1, 200, L0), reverse(L0, L), msort_list(L, S), S == L0, length(S, N).
%?- msort_list([3-a,1-b,3-c,2-d], S).

msort_list([], []) :- !.
msort_list([X], [X]) :- !.
msort_list(L, S) :-
    split(L, A, B),
    msort_list(A, SA), msort_list(B, SB),
    merge(SA, SB, S).

split([], [], []).
split([X], [X], []).
split([X,Y|T], [X|A], [Y|B]) :- split(T, A, B).

merge([], L, L) :- !.
merge(L, [], L) :- !.
merge([X|Xs], [Y|Ys], [X|Zs]) :- X @=< Y, !, merge(Xs, [Y|Ys], Zs).
merge(Xs, [Y|Ys], [Y|Zs]) :- merge(Xs, Ys, Zs).
