% Tabling: a left-recursive transitive closure over a cyclic graph
% terminates; answers are compared sorted (tabled answer order is free).
%?-sorted path(a, Y).
%?-sorted path(X, a).
%?-sorted path(X, Y).
%?- path(d, a).
%?- path(a, z).
%?- reach_set(c, L).
%?- aggregate_all(count, path(_, _), N).
%?-sorted cycle(X).

:- table path/2.
path(X, Y) :- path(X, Z), edge(Z, Y).
path(X, Y) :- edge(X, Y).

edge(a, b). edge(b, c). edge(c, a). edge(c, d). edge(e, f).

cycle(X) :- path(X, X).

% Sorted, so the tabled answer order does not show.
reach_set(X, L) :- findall(Y, path(X, Y), L0), msort(L0, L).
