% Cut semantics: in a clause, in an if-then-else condition, inside \+,
% inside call/1 (local), in a disjunction (cuts the clause), in findall.
%?- first(X).
%?- max_of(3, 7, M).
%?- max_of(7, 3, M).
%?- classify(0, C).
%?- classify(-5, C).
%?- classify(5, C).
%?- ite_cut(X).
%?- neg_cut(X).
%?- call_cut(X).
%?- disj_cut(X).
%?- disj_cut2(X).
%?- findall(X, (member(X, [a,b,c]), !), L).
%?- findall(X, first_two(X), L).
%?- once_member(X).
%?- member(X, [1,2,3]), !, X > 1.
%?- cut_fail(a).
%?- cut_fail(b).
%?- after_cut(X, Y).
%?- call((member(X, [a,b]), !)), member(Y, [1,2]).
%?- G = (member(X, [p,q]), !), call(G).
%?- t1(X).

p(1). p(2). p(3).

first(X) :- p(X), !.

max_of(X, Y, X) :- X >= Y, !.
max_of(_, Y, Y).

classify(0, zero) :- !.
classify(N, negative) :- N < 0, !.
classify(_, positive).

% A cut in the condition of -> is local to the condition.
ite_cut(X) :- ( p(Y), ! -> X = Y ; X = none ).
ite_cut(last).

% A cut inside \+ is local to the \+.
neg_cut(X) :- p(X), \+ (p(Y), !, Y > 1).

% A cut inside call/1 is local to the call.
call_cut(X) :- call((p(X), !)).
call_cut(4).

% A cut in a disjunction cuts the whole clause.
disj_cut(X) :- ( p(X), X > 1, ! ; X = none ).
disj_cut(other).

disj_cut2(X) :- ( X = a ; X = b, ! ; X = c ).
disj_cut2(d).

first_two(X) :- p(X), X < 3.

once_member(X) :- once(member(X, [x,y,z])).

cut_fail(X) :- X == a, !, fail.
cut_fail(_).

after_cut(X, Y) :- p(X), !, p(Y).

% Cut in the then-branch cuts the clause.
t1(X) :- ( true -> p(X), ! ; X = 0 ).
t1(9).
