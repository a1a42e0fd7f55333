% aggregate_all/3 with count, sum, max, min, bag, set, and on empty goals.
%?- aggregate_all(count, item(_, _), N).
%?- aggregate_all(count, item(_, 100), N).
%?- aggregate_all(sum(P), item(_, P), S).
%?- aggregate_all(sum(P), item(_, 100), S).
%?- aggregate_all(max(P), item(_, P), M).
%?- aggregate_all(min(P), item(_, P), M).
%?- aggregate_all(max(P), item(_, 100), M).
%?- aggregate_all(bag(N), item(N, _), B).
%?- aggregate_all(set(N), item(N, _), S).
%?- aggregate_all(set(P), item(_, P), S).
%?- aggregate_all(bag(X), fail, B).
%?- aggregate_all(sum(X), member(X, [1, 2.5, 3]), S).
%?- aggregate_all(max(X), member(X, [1, 3.0, 2]), M).
%?- aggregate_all(count, member(_, [a,b,c]), 3).
%?- aggregate_all(sum(X*2), member(X, [1,2,3]), S).
%?- cheap_count(C).

item(apple, 3). item(pear, 5). item(plum, 2). item(fig, 5). item(kiwi, 1).

cheap_count(C) :- aggregate_all(count, (item(_, P), P < 4), C).
