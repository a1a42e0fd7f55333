% Directives run at load time: dynamic declarations, assertions, op/3,
% and facts asserted from a directive before and after static clauses.
%?- counter(N).
%?- setting(K, V).
%?- findall(X, item(X), L).
%?- X = (a ==> b).
%?- rule(R).
%?- loaded_ok.
%?- config(debug, D).
%?- aggregate_all(count, setting(_, _), N).

:- dynamic counter/1.
:- dynamic setting/2.
:- dynamic item/1.
:- op(800, xfx, ==>).

:- assertz(counter(0)).
:- assertz(setting(mode, fast)), assertz(setting(level, 3)).

item(static1).
item(static2).

:- assertz(item(from_directive)).
:- asserta(item(first)).

:- retract(counter(0)), assertz(counter(42)).

rule(a ==> b).
rule((x, y) ==> z).

loaded_ok :- counter(42), item(first).


config(debug, D) :- ( setting(debug, D0) -> D = D0 ; D = off ).
