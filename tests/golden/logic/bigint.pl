% Large integers that stay inside 61 bits (|x| < 2^60): products, powers,
% factorials, exact division, comparisons.
%?- X is 2 ** 60 - 1.
%?- X is -(2 ** 60).
%?- X is 2 ** 59 + 2 ** 58.
%?- fact(18, F).
%?- fact(19, F), F2 is F // 19, fact(18, F2).
%?- X is 1000000007 * 1000000007.
%?- X is 1000000007 * 1000000007 mod 998244353.
%?- X is 3 ** 37.
%?- X is 7 ^ 21.
%?- X is (2 ** 60 - 1) // 3.
%?- X is (2 ** 60 - 1) mod 7.
%?- X is 2 ** 60 - 1, Y is X >> 30, Z is Y << 30.
%?- X is 1152921504606846975, X > 1152921504606846974.
%?- X is abs(-1152921504606846975).
%?- X is msb(1152921504606846975).
%?- X is gcd(1152921504606846975, 3 ** 20).
%?- power_mod(3, 200, 1000000007, P).
%?- sum_to(10000, S).
%?- X is 576460752303423487 + 576460752303423488.

fact(0, 1) :- !.
fact(N, F) :- N1 is N - 1, fact(N1, F1), F is N * F1.

% Square-and-multiply with every intermediate below 2^60.
power_mod(_, 0, _, 1) :- !.
power_mod(B, E, M, R) :-
    E1 is E // 2, power_mod(B, E1, M, R1),
    R2 is R1 * R1 mod M,
    ( E mod 2 =:= 1 -> R is R2 * B mod M ; R = R2 ).

sum_to(N, S) :- sum_to(N, 0, S).
sum_to(0, S, S) :- !.
sum_to(N, A, S) :- A1 is A + N * N * N, N1 is N - 1, sum_to(N1, A1, S).
