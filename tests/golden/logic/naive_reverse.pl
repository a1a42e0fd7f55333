% Naive reverse of a 30-element list (the classic LIPS benchmark), repeated.
%?- range(1, 30, L), nrev(L, R).
%?- range(1, 30, L), bench(100, L), nrev(L, [X|_]).
%?- nrev([], R).
%?- nrev(R, [a]), !.

app([], L, L).
app([H|T], L, [H|R]) :- app(T, L, R).

nrev([], []).
nrev([H|T], R) :- nrev(T, RT), app(RT, [H], R).

range(N, M, []) :- N > M, !.
range(N, M, [N|T]) :- N1 is N + 1, range(N1, M, T).

bench(0, _) :- !.
bench(N, L) :- nrev(L, _), N1 is N - 1, bench(N1, L).
