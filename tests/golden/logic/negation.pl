% Negation as failure: \+, not/1, nested negation, negation and cut.
%?- \+ member(z, [a,b]).
%?- \+ member(a, [a,b]).
%?- not(member(z, [a,b])).
%?- not(not(member(a, [a,b]))).
%?- \+ \+ X = a.
%?- \+ \+ (X = a, Y = b), var(X), var(Y).
%?- \+ X = a.
%?- bachelor(X).
%?- innocent(P).
%?- member(X, [1,2,3,4]), \+ even(X).
%?- \+ (member(X, [1,3]), even(X)).
%?- safe_div(X).
%?- \+ fail, \+ \+ true.
%?- exactly_one_q(W).
%?- different(a, b).
%?- different(a, a).

man(john). man(bob). man(tom).
married(john).
bachelor(X) :- man(X), \+ married(X).

suspect(ann). suspect(ben). suspect(cat).
alibi(ben).
guilty(P) :- suspect(P), \+ alibi(P), P \== cat.
innocent(P) :- suspect(P), \+ guilty(P).

even(X) :- 0 is X mod 2.

% Negation whose inner goal uses a cut.
no_big(L) :- \+ (member(X, L), X > 10, !).
safe_div(L) :- member(L, [[1,2],[3,20],[]]), no_big(L).

q(1). q(2).
% \+ over a goal with several solutions: only existence matters.
exactly_one_q(W) :- q(W), \+ (q(V), V \== W, V < W).

different(X, Y) :- \+ X = Y.
