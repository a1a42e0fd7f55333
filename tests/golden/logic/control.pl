% Meta-call and control: call/1..8, once/1, ignore/1, forall/2, true/fail/false,
% goals built at run time.
%?- call(member(X), [a,b]).
%?- call(append([1]), [2], L).
%?- call(plus, 1, 2, X).
%?- call(add4, 1, 2, 3, 4, S).
%?- call(add5, 1, 2, 3, 4, 5, S).
%?- call(add6, 1, 2, 3, 4, 5, 6, S).
%?- call(add7, 1, 2, 3, 4, 5, 6, 7, S).
%?- G = format_ok(x), call(G).
%?- G =.. [member, X, [p, q]], call(G).
%?- once(member(X, [a,b,c])).
%?- once((member(X, [1,2,3]), X > 1)).
%?- once(fail).
%?- ignore(fail).
%?- ignore(member(X, [a,b])).
%?- forall(member(X, [2,4,6]), 0 is X mod 2).
%?- forall(fail, true).
%?- true.
%?- fail.
%?- false.
%?- call((fail ; true)).
%?- call(;, X = 1, X = 2).
%?- call(',', X = 1, Y = 2).
%?- twice(member(X, [a,b])).
%?- apply_all([inc, inc, dbl], 3, R).
%?- not(fail), not(not(true)).
%?- call(\+, fail).
%?- maplist(call, [true, X = 1, member(Y, [z])]).

format_ok(_).
add4(A, B, C, D, S) :- S is A+B+C+D.
add5(A, B, C, D, E, S) :- S is A+B+C+D+E.
add6(A, B, C, D, E, F, S) :- S is A+B+C+D+E+F.
add7(A, B, C, D, E, F, G, S) :- S is A+B+C+D+E+F+G.

twice(G) :- call(G), call(G).

inc(X, Y) :- Y is X + 1.
dbl(X, Y) :- Y is X * 2.
apply_all([], X, X).
apply_all([F|Fs], X, R) :- call(F, X, Y), apply_all(Fs, Y, R).
