% msort/2, sort/2, sort/4, predsort/3 and the standard order of terms.
%?- msort([b,a,c,a], X).
%?- sort([b,a,c,a], X).
%?- sort([3,1,2,3,1], X).
%?- sort(0, @>=, [1,3,2,3], X).
%?- sort(0, @=<, [1,3,2,3], X).
%?- sort(0, @<, [c,a,b,a], X).
%?- sort(0, @>, [c,a,b,a], X).
%?- sort(1, @<, [f(2,a),f(1,b),f(2,c),f(1,d)], X).
%?- sort(1, @=<, [f(2,a),f(1,b),f(2,c),f(1,d)], X).
%?- sort(1, @>=, [f(2,a),f(1,b),f(2,c),f(1,d)], X).
%?- sort(2, @>, [p(x,1),p(y,3),p(z,1)], X).
%?- msort([f(b), 1, a, 2.0, Z, g(a,b), [x], foo(a)], X).
%?- msort([c, b(1), a(2,1), a(1,2), [], 1.0, 1], X).
%?- sort([1, 1.0], X).
%?- msort([1.0, 1], X).
%?- compare(O, 1, 1.0).
%?- compare(O, 2, 1.5).
%?- compare(O, f(a), g).
%?- compare(O, f(b), f(a,a)).
%?- compare(O, [], a).
%?- predsort(by_length, [[a,b],[c],[d,e,f],[g]], X).
%?- predsort(by_length_keep, [[a,b],[c],[d,e,f],[g]], X).
%?- sort([], X).
%?- msort([z], X).

% Equal lengths compare '=', so predsort drops the later one.
by_length(O, A, B) :- length(A, LA), length(B, LB), compare(O, LA, LB).

by_length_keep(O, A, B) :-
    length(A, LA), length(B, LB), compare(O0, LA, LB),
    ( O0 == (=) -> compare(O, A, B) ; O = O0 ).
