% findall/3,4, bagof/3 and setof/3 with ^ and free variables. bagof/setof
% enumerate one solution per binding of the free variables, in sorted order
% of those bindings.
%?- findall(X, p(X, _), L).
%?- findall(X-Y, p(X, Y), L).
%?- findall(X, p(X, nothing), L).
%?- findall(X, member(X, [a,b]), L, [c,d]).
%?- bagof(X, p(X, Y), L).
%?- bagof(X, Y^p(X, Y), L).
%?- setof(X, Y^p(X, Y), L).
%?- setof(Y, X^p(X, Y), L).
%?- setof(X, p(X, Y), L).
%?- bagof(X, p(X, nothing), L).
%?- setof(X, p(X, nothing), L).
%?- setof(X-Y, p(X, Y), L).
%?- bagof(N, age(N, A), L).
%?- setof(A-N, age(N, A), L).
%?- setof(N, A^age(N, A), L).
%?- bagof(C, parent_of(P, C), Cs).
%?- setof(P, C^parent_of(P, C), Ps).
%?- setof(C, P^G^(parent_of(G, P), parent_of(P, C)), GCs).
%?- setof(G-C, P^(parent_of(G, P), parent_of(P, C)), L).
%?- bagof(X, member(X, [c,a,b,a]), L).
%?- setof(X, member(X, [c,a,b,a]), L).
%?- bagof(X-Z, member(X-Z, [2-b, 1-a, 2-a]), L).
%?- bagof(X, member(X-Z, [2-b, 1-a, 2-a]), L).
%?- setof(K, V^member(K-V, [b-1, a-2, b-3]), Ks).
%?- findall(X, (member(X, [1,2,3]), X > 1), L), sum_list(L, S).
%?- findall(L, bagof(X, p(X, Y), L), Ls).
%?- setof(X, member(X, [f(B), f(A)]), L).
%?- aggregate_all(count, p(_, _), N).
%?- forall(p(X, _), atom(X)).
%?- forall(member(X, [1,2,a]), integer(X)).

p(b, 1). p(a, 2). p(c, 1). p(a, 1). p(b, 3).

age(peter, 7). age(ann, 11). age(pat, 8). age(tom, 5). age(mike, 11).

parent_of(tom, bob). parent_of(tom, liz). parent_of(bob, ann).
parent_of(bob, pat). parent_of(pat, jim). parent_of(pam, bob).
