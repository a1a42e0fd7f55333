% Queries whose error is not caught: only exit 2 and the answers printed
% before the error are compared (the message text is ours, not SWI's).
%?- X is foo + 1.
%?- undefined_pred(1).
%?- member(X, [1,2,a,3]), Y is X + 1.
%?- p(X).
%?- atom_length(X, Y).
%?- X is 1 / 0.
%?- throw(my_error).
%?- member(X, [a,b]), throw(stop(X)).
%?- call(1).
%?- q(X), X > 1.
%?- between(1, 3, X), ( X =:= 3 -> throw(done) ; true ).
%?- atom_codes(X, Y).
%?- functor(T, foo, -1).
%?- arg(x, f(a), _).
%?- findall(X, (member(X, [1,2]), X > a), L).

p(1).
p(2).
p(X) :- X is nothing * 2.

q(1). q(2). q(b). q(3).
