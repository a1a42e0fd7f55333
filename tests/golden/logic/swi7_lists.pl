% SWI-Prolog 7 specifics that the engine follows: [] is a reserved symbol, not
% an atom, and sorts before every atom; the list constructor is '[|]'/2.
%?- atom([]).
%?- atomic([]).
%?- [] == '[]'.
%?- compare(O, [], 'A').
%?- msort([b, [], 'B', a], L).
%?- [a,b] =.. L.
%?- functor([x], N, A).
%?- X =.. ['[|]', a, []].
%?- functor(T, '[|]', 2).
