% between/3, succ/2 and plus/3 in their modes.
%?- between(1, 3, X).
%?- between(3, 1, X).
%?- between(1, 3, 2).
%?- between(1, 3, 5).
%?- between(5, 5, X).
%?- between(1, inf, X), X > 3, !.
%?- between(-2, 1, X).
%?- succ(3, X).
%?- succ(X, 4).
%?- succ(X, 1).
%?- succ(0, X).
%?- succ(X, 0).
%?- succ(3, 4).
%?- plus(2, 3, X).
%?- plus(2, X, 7).
%?- plus(X, 3, 7).
%?- plus(-1, 1, X).
%?- findall(X-Y, (between(1, 3, X), between(X, 3, Y)), L).
%?- aggregate_all(count, between(1, 1000, _), N).
