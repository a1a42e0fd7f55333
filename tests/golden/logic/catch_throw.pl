% catch/3 and throw/1: user balls, ISO error terms (only the formal part is
% bound: the context term is implementation-specific), rethrow, bindings undone.
%?- catch(throw(my_ball), B, true).
%?- catch(throw(f(X)), f(Y), true).
%?- catch((X = 1, throw(oops)), oops, true).
%?- catch(member(X, [1,2,3]), _, true).
%?- catch(throw(a), b, true).
%?- catch(catch(throw(a), b, R = inner), a, R = outer).
%?- catch(catch(throw(a), E, (R1 = E, throw(again))), again, R2 = outer).
%?- err(X is foo + 1, E).
%?- err(X is 1 / 0, E).
%?- err(X is 1 mod 0, E).
%?- err(X is a + 1, E).
%?- err(atom_length(X, Y), E).
%?- err(atom_length(abc, foo), E).
%?- err(X is Y + 1, E).
%?- err(foo(1) =.. X, E).
%?- err(functor(F, N, 2), E).
%?- err(arg(x, f(a), A), E).
%?- err(atom_codes(X, Y), E).
%?- err(call(1), E).
%?- err(succ(X, 0), E).
%?- err_kind(number_codes(N, [0'a]), K).
%?- err(X is 2 + abc, E).
%?- err(msort(a, X), E).
%?- safe_divide(10, 2, R).
%?- safe_divide(10, 0, R).
%?- catch(throw(error(type_error(integer, abc), ctx)), error(type_error(T, V), _), true).
%?- catch(number_codes(N, [0'1, 0'2]), _, fail).
%?- catch((member(X, [1,2,3]), X >= 2, throw(found(X))), found(Y), true).
%?- catch(fail, _, true).
%?- catch(true, _, fail).

err(Goal, E) :- catch(Goal, error(E, _), true).

safe_divide(X, Y, R) :-
    catch(R is X / Y, error(evaluation_error(E), _), R = error(E)).

% Only the error's functor: the syntax_error message text is implementation-specific.
err_kind(Goal, K) :- catch(Goal, error(E, _), true), nonvar(E), functor(E, K, _).
