% Calling an undefined predicate raises existence_error(procedure, Name/Arity).
% The queries go through helpers that keep only the formal error term: the
% context part of an error is implementation-specific.
%?- unknown(undefined_pred(1), PI).
%?- unknown(no_such, PI).
%?- unknown(call(nope, a, b), PI).
%?- unknown(maybe_call(ghost), PI).
%?- unknown((member(X, [1,2]), undefined_pred(X)), PI).
%?- unknown(defined(x), PI).
%?- dyn(X).
%?- safe_call(undefined_pred(x), R).
%?- safe_call(defined(x), R).
%?- safe_call(fail, R).
%?- G = missing(1), unknown(G, PI).
%?- \+ catch(undefined_pred, _, fail).
%?- formal(undefined_pred(1), E).

:- dynamic dyn/1.

defined(_).
maybe_call(G) :- call(G).

unknown(G, PI) :- catch(G, error(existence_error(procedure, PI), _), true).

formal(G, E) :- catch(G, error(E, _), true).

safe_call(G, R) :-
    catch((call(G) -> R = true ; R = false), error(existence_error(procedure, PI), _), R = unknown(PI)).
