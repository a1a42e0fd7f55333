% maplist/2..5 and foldl/4..6 with user-defined closures.
%?- maplist(positive, [1,2,3]).
%?- maplist(positive, [1,-2,3]).
%?- maplist(double, [1,2,3], L).
%?- maplist(double, L, [2,4,6]).
%?- maplist(add3, [1,2], [10,20], L).
%?- maplist(sum3, [1,2], [3,4], [5,6], L).
%?- maplist(double, [], L).
%?- maplist(succ, L, [1,2,3]).
%?- maplist(=(X), [A,B,C]).
%?- length(L, 3), maplist(=(z), L).
%?- foldl(plus, [1,2,3], 0, S).
%?- foldl(push, [a,b,c], [], R).
%?- foldl(dot, [1,2,3], [4,5,6], 0, D).
%?- foldl(sum3acc, [1,2], [3,4], [5,6], 0, S).
%?- maplist(between(1), [2,2], L).

positive(X) :- X > 0.
double(X, Y) :- Y is 2*X.
add3(X, Y, Z) :- Z is X + Y.
sum3(X, Y, Z, S) :- S is X + Y + Z.
push(X, Acc, [X|Acc]).
dot(X, Y, A0, A) :- A is A0 + X*Y.
sum3acc(X, Y, Z, A0, A) :- A is A0 + X + Y + Z.
