% Arithmetic comparison across int/float, min/max with mixed types,
% and the difference between =:= and == / =.
%?- 1 =:= 1.0.
%?- 1 == 1.0.
%?- 1 = 1.0.
%?- 1 =\= 2.
%?- 2 < 2.5.
%?- 3 > 2.999.
%?- 2.0 =< 2.
%?- 2 >= 2.0.
%?- 1 + 2 =:= 3.
%?- 0.1 + 0.2 =:= 0.3.
%?- 0.1 + 0.2 > 0.3.
%?- X is max(1, 2.0).
%?- X is max(2, 1.0).
%?- X is min(1, 2.0).
%?- X is min(2.5, 2).
%?- X is max(1, 1.0).
%?- X is min(1, 1.0).
%?- X is max(-3, -3.5).
%?- X = 5, X > 3, X < 10.
%?- between(1, 10, X), X * X > 30.
%?- X is 2, Y is X * 1.0, X =:= Y, X \== Y.
%?- X is 10 - 2 * 3, X =:= 4.
%?- 1.0e10 =:= 10000000000.
%?- -0.0 =:= 0.0.
%?- -0.0 == 0.0.
%?- X is 5, ( X > 3 -> R = big ; R = small ).
%?- max_list([2, 3.0, 1], M).
%?- min_list([2, 1.0, 1], M).
