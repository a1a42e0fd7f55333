% Naive reverse of a 30-element list: 496 logical inferences per run.
app([], L, L).
app([H|T], L, [H|R]) :- app(T, L, R).
nrev([], []).
nrev([H|T], R) :- nrev(T, RT), app(RT, [H], R).
range(N, N, [N]) :- !.
range(I, N, [I|T]) :- I < N, I1 is I + 1, range(I1, N, T).
nrev_loop(N) :- range(1, 30, L), between(1, N, _), nrev(L, _), fail.
nrev_loop(_).
% The same loop with an empty body, to subtract the loop's own cost.
dummy(_, _).
empty_loop(N) :- range(1, 30, L), between(1, N, _), dummy(L, _), fail.
empty_loop(_).
