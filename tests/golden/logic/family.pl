% A family database: recursive ancestor, siblings, cousins, generations.
%?- parent(tom, X).
%?- grandparent(tom, X).
%?- ancestor(X, jim).
%?- ancestor(pam, X).
%?- sibling(ann, X).
%?- sibling(X, Y), X @< Y.
%?- cousin(X, Y), X @< Y.
%?- mother(M, bob).
%?- descendants(tom, L).
%?- generation(jim, pam, N).
%?- \+ ancestor(jim, _).
%?- setof(P, C^parent(P, C), Ps).

parent(pam, bob). parent(tom, bob). parent(tom, liz).
parent(bob, ann). parent(bob, pat). parent(pat, jim).
parent(liz, joe). parent(liz, kim).

female(pam). female(liz). female(ann). female(pat). female(kim).

mother(M, C) :- parent(M, C), female(M).
grandparent(G, C) :- parent(G, P), parent(P, C).
ancestor(A, D) :- parent(A, D).
ancestor(A, D) :- parent(A, X), ancestor(X, D).
sibling(X, Y) :- parent(P, X), parent(P, Y), X \== Y.
cousin(X, Y) :- parent(PX, X), parent(PY, Y), sibling(PX, PY).
descendants(A, L) :- findall(D, ancestor(A, D), L).
generation(D, A, 1) :- parent(A, D), !.
generation(D, A, N) :- parent(A, X), generation(D, X, N0), N is N0 + 1.
