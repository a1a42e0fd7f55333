% Floats: printing (shortest round-trip, exponent forms), float functions,
% rounding, mixed int/float arithmetic.
%?- X is 0.1 + 0.2.
%?- X is 1.0e10.
%?- X is 1.0e15.
%?- X is 1.0e16.
%?- X is 1.0e22.
%?- X is 123456789012345.0.
%?- X is 1.5e300 * 1.0e5.
%?- X is 1.0e-4.
%?- X is 1.0e-5.
%?- X is 0.000123.
%?- X is 1 / 3.0.
%?- X is 2 / 3.0.
%?- X is 1.0.
%?- X is 3.0 * 2.
%?- X is -0.5.
%?- X is 100.0.
%?- X is 1.0e100.
%?- X is 2.5e-10.
%?- X is sqrt(2).
%?- X is sqrt(16).
%?- X is 2 ** 0.5.
%?- X is 2.0 ** 3.
%?- X is 2 ** -1.
%?- X is 9 ** 0.5.
%?- X is exp(1).
%?- X is log(10).
%?- X is log(exp(2)).
%?- X is sin(pi).
%?- X is cos(0).
%?- X is atan(1) * 4.
%?- X is pi.
%?- X is e.
%?- X is truncate(3.7).
%?- X is truncate(-3.7).
%?- X is round(2.5).
%?- X is round(-2.5).
%?- X is round(3.49).
%?- X is ceiling(2.1).
%?- X is ceiling(-2.1).
%?- X is floor(2.9).
%?- X is floor(-2.1).
%?- X is float(7).
%?- X is float_integer_part(3.7).
%?- X is float_integer_part(-3.7).
%?- X is float_fractional_part(2.25).
%?- X is float_fractional_part(-2.25).
%?- X is abs(-2.5).
%?- X is sign(-2.5).
%?- X is 7.0 / 2.
%?- X is 1.0e10 + 1.
%?- X is 10.0 ** 15.
%?- X is 5 * 1.1.
%?- X is 3.0 - 3.
%?- X is -(0.0).
%?- X is 1.0 * 123456789.
%?- X is 22 / 7.0.
%?- X is 0.1 * 3.
%?- X is 1.0e15 + 0.3.
