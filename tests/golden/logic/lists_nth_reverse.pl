% reverse/2, nth0/3, nth1/3, length/2 in their modes.
%?- reverse([1,2,3], X).
%?- reverse([], X).
%?- reverse(X, [a,b]).
%?- nth0(1, [a,b,c], X).
%?- nth1(1, [a,b,c], X).
%?- nth0(I, [a,b,c], X).
%?- nth1(I, [a,b,c], c).
%?- nth1(5, [a,b,c], X).
%?- nth0(I, [a,b,a], a).
%?- length([a,b,c], N).
%?- length(L, 2).
%?- length(L, N), N >= 2, !.
%?- length([a|T], 3).
%?- length(L, 0).
%?- is_list([a|_]).
%?- is_list([a,b]).
