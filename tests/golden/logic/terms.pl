% Term inspection and construction: =.., functor/3, arg/3, copy_term/2, and
% type tests.
%?- f(a, b) =.. L.
%?- X =.. [g, 1, 2].
%?- a =.. L.
%?- 42 =.. L.
%?- X =.. [foo].
%?- functor(f(a, b, c), N, A).
%?- functor(T, point, 3).
%?- functor(foo, N, A).
%?- functor(T, foo, 0).
%?- functor(3.5, N, A).
%?- arg(2, f(a, b, c), X).
%?- arg(N, f(a, b, c), X).
%?- arg(4, f(a, b, c), X).
%?- arg(1, f(X), 7).
%?- copy_term(f(X, Y, X), C).
%?- copy_term(f(X, Y, X), f(1, 2, Z)).
%?- X = g(A), copy_term(X, Y), A = 1.
%?- copy_term([a, B, c], L), L = [_, q, _].
%?- var(X).
%?- var(f(X)).
%?- nonvar(f(X)).
%?- ground(f(a, [b])).
%?- ground(f(a, [B])).
%?- atom(abc).
%?- atom('hello world').
%?- atom(1).
%?- number(1.5).
%?- integer(3).
%?- integer(3.0).
%?- float(3.0).
%?- atomic(abc).
%?- atomic(12).
%?- atomic(f(x)).
%?- compound(f(x)).
%?- compound([a]).
%?- compound(a).
%?- callable(foo).
%?- callable(foo(1)).
%?- callable(3).
%?- is_list([a|T]).
%?- type_of(X, T).
%?- type_of(abc, T).
%?- type_of(1.0, T).
%?- type_of(f(y), T).
%?- type_of(7, T).
%?- subst(a, z, f(a, g(a, b), [a]), R).
%?- term_size(f(g(a), [b, c]), S).

type_of(X, var) :- var(X), !.
type_of(X, integer) :- integer(X), !.
type_of(X, float) :- float(X), !.
type_of(X, atom) :- atom(X), !.
type_of(X, compound) :- compound(X).

% Replace every occurrence of the atom Old by New, via =..
subst(Old, New, T, New) :- T == Old, !.
subst(_, _, T, T) :- atomic(T), !.
subst(Old, New, T, R) :-
    T =.. [F|Args],
    maplist(subst(Old, New), Args, Args1),
    R =.. [F|Args1].

term_size(T, 1) :- atomic(T), !.
term_size(T, S) :-
    functor(T, _, N),
    findall(S1, (between(1, N, I), arg(I, T, A), term_size(A, S1)), Ss),
    sum_list(Ss, S0), S is S0 + 1.
