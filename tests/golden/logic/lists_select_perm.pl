% permutation/2, select/3, selectchk/3, subtract/3, intersection/3, union/3, delete/3.
%?- permutation([1,2,3], P).
%?- permutation([a,b], [b,a]).
%?- findall(P, permutation([a,b,c,d], P), Ps), length(Ps, N).
%?- select(X, [a,b,c], R).
%?- select(b, L, [a,c]).
%?- select(x, [a,x,b,x], R).
%?- selectchk(x, [a,x,b,x], R).
%?- selectchk(z, [a,b], R).
%?- subtract([1,2,3,4,2], [2,4], X).
%?- intersection([a,b,c,a], [c,a,d], X).
%?- union([a,b], [b,c], X).
%?- union([a,a], [b], X).
%?- delete([a,b,a,c], a, X).
%?- delete([f(1),g(2),f(3)], f(_), X).
%?- include(small, [1,5,2,7,3], L).
%?- exclude(small, [1,5,2,7,3], L).
%?- partition(small, [1,5,2,7,3], I, E).

small(X) :- X < 4.
