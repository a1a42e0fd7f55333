% Dynamic database: assert/asserta/assertz/retract/retractall and the
% logical update view (a running call sees the clauses as they were when it
% started).
%?- counter(X).
%?- assertz(fact(d)), findall(X, fact(X), L).
%?- asserta(fact(z)), findall(X, fact(X), L).
%?- assert(fact(e)), findall(X, fact(X), L).
%?- retract(fact(b)), findall(X, fact(X), L).
%?- retract(fact(X)).
%?- retract(fact(nope)).
%?- retractall(fact(_)), findall(X, fact(X), L).
%?- retractall(never_defined(_)), \+ never_defined(_).
%?- incr, incr, incr, counter(X).
%?- luv_assert(L).
%?- luv_retract(L).
%?- assertz((double(X, Y) :- Y is 2 * X)), double(21, Z).
%?- assertz(fact(f(A, A))), fact(f(1, B)).
%?- retract((rule(X) :- Body)).
%?- assertz(fact(x)), retract(fact(x)), \+ fact(x).
%?- fact(X), assertz(fact(X)), fail ; findall(Y, fact(Y), L).
%?- empty_dyn(X).

:- dynamic fact/1.
:- dynamic counter/1.
:- dynamic seen/1.
:- dynamic rule/1.
:- dynamic empty_dyn/1.
:- dynamic double/2.

fact(a). fact(b). fact(c).
counter(0).
rule(X) :- fact(X), X \== b.

incr :- retract(counter(N)), N1 is N + 1, assertz(counter(N1)).

% Logical update view: clauses added while iterating are not seen by that iteration.
luv_assert(L) :- forall(fact(X), assertz(fact(new(X)))), findall(Y, fact(Y), L).
% Clauses retracted while iterating are still seen by that iteration.
luv_retract(L) :- findall(X, (fact(X), retractall(fact(_))), L).
