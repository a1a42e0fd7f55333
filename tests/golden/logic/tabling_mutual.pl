% Tabling with mutual recursion: even/odd-length walks in a cyclic graph,
% and a doubly recursive same-generation relation.
%?-sorted even(a, Y).
%?-sorted odd(a, Y).
%?- even(a, a).
%?- odd(a, a).
%?-sorted sg(X, Y).
%?- aggregate_all(count, sg(_, _), N).

:- table even/2, odd/2.
even(X, X) :- node(X).
even(X, Y) :- odd(X, Z), arc(Z, Y).
odd(X, Y) :- even(X, Z), arc(Z, Y).

node(a). node(b). node(c). node(d).
arc(a, b). arc(b, c). arc(c, a). arc(c, d).

:- table sg/2.
sg(X, X) :- person(X).
sg(X, Y) :- par(X, XP), sg(XP, YP), par(Y, YP).

person(ann). person(bob). person(cy). person(dee). person(eve).
par(bob, ann). par(cy, ann). par(dee, bob). par(eve, cy).
