% append/3 in all its modes, append/2, last/2, nextto/3.
%?- append([a], [b], X).
%?- append(X, Y, [a,b,c]).
%?- append(X, [c], [a,b,c]).
%?- append([a,b], X, [a,b,c,d]).
%?- append([a|T], [z], [a,b,z]).
%?- append(X, [d], [a,b,c]).
%?- append([], [], X).
%?- append(X, Y, Z), X = [1,2], !.
%?- append([[1],[2,3],[],[4]], L).
%?- length(Ls, 2), append(Ls, [a,b]).
%?- last([1,2,3], X).
%?- last([], X).
%?- nextto(X, Y, [1,2,3]).
%?- nextto(2, Y, [1,2,3,2,5]).
%?- my_prefix(P, [x,y,z]).
%?- my_suffix(S, [x,y,z]).
%?- my_sublist([b,c], [a,b,c,d]).

my_prefix(P, L) :- append(P, _, L).
my_suffix(S, L) :- append(_, S, L).
my_sublist(S, L) :- append(_, R, L), append(S, _, R).
