sumlist([], 0).
sumlist([X|T], S) :- sumlist(T, S0), S is S0 + X + 100.
numlist(a, b, c).
