% The list constructor is '[|]'/2, as in SWI-Prolog 7. (strata keeps the traditional []:
% an atom equal to '[]', as ProbLog has it, so SWI 7's reserved-symbol [] is not tested here.)
%?- atomic([]).
%?- [a,b] =.. L.
%?- functor([x], N, A).
%?- X =.. ['[|]', a, []].
%?- functor(T, '[|]', 2).
%?- compare(O, [], [a]).
%?- msort([[b], [], [a]], L).
