% Deep recursion: a million-step non-tail-recursive count, long lists, and a
% tail-recursive loop. The big terms stay inside helper predicates so the
% printed answers are short.
%?- count_up(1000000, N).
%?- long_var_list(1000000, N).
%?- sum_numlist(1000000, S).
%?- my_length_of(300000, N).
%?- loop(3000000, done, R).
%?- rev_first(500000, F).
%?- sorted_ends(200000, A, B, Z).
%?- deep_depth(100000, D).
%?- findall_length(200000, N).
%?- append_last(100000, E).
%?- count_down_to(1000000, X).

% Not tail recursive: the addition happens after the recursive call returns.
count_up(0, 0) :- !.
count_up(N, C) :- N1 is N - 1, count_up(N1, C1), C is C1 + 1.

long_var_list(Len, N) :- length(L, Len), last(L, x), length(L, N), !.

sum_numlist(N, S) :- numlist(1, N, L), sum_list(L, S).

my_length_of(Len, N) :- numlist(1, Len, L), my_length(L, N).
my_length([], 0).
my_length([_|T], N) :- my_length(T, N0), N is N0 + 1.

loop(0, R, R) :- !.
loop(N, A, R) :- N1 is N - 1, loop(N1, A, R).

rev_first(N, F) :- numlist(1, N, L), reverse(L, [F|_]).

sorted_ends(N, A, B, Z) :- make_list(N, L), msort(L, S), S = [A,B|_], last(S, Z).
make_list(0, []) :- !.
make_list(N, [X|T]) :- X is (N * 7919) mod 100003, N1 is N - 1, make_list(N1, T).

deep_depth(N, D) :- deep_term(N, T), depth(T, D).
deep_term(0, leaf) :- !.
deep_term(N, s(T)) :- N1 is N - 1, deep_term(N1, T).
depth(leaf, 0).
depth(s(T), D) :- depth(T, D0), D is D0 + 1.

findall_length(N, Len) :- numlist(1, N, L), findall(X, member(X, L), L2), length(L2, Len).

append_last(N, E) :- numlist(1, N, L), append(L, [end], L2), last(L2, E).

% Non-tail recursion through a conjunction, a disjunction and an if-then-else.
count_down_to(0, zero) :- !.
count_down_to(N, X) :- N1 is N - 1, ( N1 >= 0 -> count_down_to(N1, X), true ; X = never ).
