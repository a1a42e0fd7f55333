% Integer arithmetic: // mod rem with negative operands, bit operations,
% gcd, msb, abs, sign, min/max, succ/plus, 61-bit-safe large values.
%?- X is 7 // 2.
%?- X is -7 // 2.
%?- X is 7 // -2.
%?- X is -7 // -2.
%?- X is 7 mod 2.
%?- X is -7 mod 2.
%?- X is 7 mod -2.
%?- X is -7 mod -2.
%?- X is 7 rem 2.
%?- X is -7 rem 2.
%?- X is 7 rem -2.
%?- X is -7 rem -2.
%?- X is gcd(12, 18).
%?- X is gcd(-12, 18).
%?- X is gcd(0, 5).
%?- X is msb(1).
%?- X is msb(1000).
%?- X is 1 << 10.
%?- X is 1024 >> 3.
%?- X is -16 >> 2.
%?- X is 5 /\ 3.
%?- X is 5 \/ 3.
%?- X is 5 xor 3.
%?- X is \ 5.
%?- X is abs(-7).
%?- X is sign(-7).
%?- X is sign(0).
%?- X is sign(3).
%?- X is min(3, 9).
%?- X is max(3, 9).
%?- X is 2 + 3 * 4 - 1.
%?- X is (2 + 3) * 4.
%?- X is 2 - 3 - 4.
%?- X is 2 ** 10.
%?- X is 2 ^ 10.
%?- X is -2 ^ 3.
%?- X is 7 - -3.
%?- X is - (4).
%?- X is 1 << 59.
%?- X is (1 << 59) - 1 + (1 << 59).
%?- X is 999999999 * 999999999.
%?- X is -(1 << 59) * 2.
%?- X is 123456789 * 1000000000 + 987654321.
%?- fact(19, F).
%?- X is 1152921504606846975 // 1000.
%?- X is 1152921504606846975 mod 1000003.
%?- X = 3, Y is X * X + 1.
%?- X is 10 / 2.
%?- X is 10 / 4.
%?- X is -7 / 2.
%?- X is truncate(7 / 2).
%?- X is integer(2.5).
%?- X is integer(-2.5).
%?- X is integer(3.4).

fact(0, 1) :- !.
fact(N, F) :- N1 is N - 1, fact(N1, F1), F is N * F1.
