% Binary search trees: insert, membership, traversals, height, from a list.
%?- list_tree([5,3,8,1,4,7,9], T).
%?- list_tree([5,3,8,1,4,7,9], T), inorder(T, L).
%?- list_tree([5,3,8,1,4,7,9], T), preorder(T, L).
%?- list_tree([5,3,8,1,4,7,9], T), height(T, H).
%?- list_tree([5,3,8], T), in_tree(8, T).
%?- list_tree([5,3,8], T), in_tree(6, T).
%?- list_tree([], T).
%?- list_tree([2,2,1], T), count_nodes(T, N).
%?- list_tree([c,a,b], T), inorder(T, L).
%?- numlist(1, 100, L), list_tree(L, T), height(T, H).
%?- list_tree([4,2,6,1,3,5,7], T), leaves(T, Ls).
%?- list_tree([4,2,6], T), mirror(T, M), inorder(M, L).

insert(X, nil, t(nil, X, nil)).
insert(X, t(L, V, R), t(L1, V, R)) :- X @< V, !, insert(X, L, L1).
insert(X, t(L, V, R), t(L, V, R1)) :- X @> V, !, insert(X, R, R1).
insert(X, t(L, X, R), t(L, X, R)).

list_tree(L, T) :- foldl(insert, L, nil, T).

in_tree(X, t(_, X, _)) :- !.
in_tree(X, t(L, V, _)) :- X @< V, !, in_tree(X, L).
in_tree(X, t(_, _, R)) :- in_tree(X, R).

inorder(nil, []).
inorder(t(L, V, R), Xs) :- inorder(L, Ls), inorder(R, Rs), append(Ls, [V|Rs], Xs).

preorder(nil, []).
preorder(t(L, V, R), [V|Xs]) :- preorder(L, Ls), preorder(R, Rs), append(Ls, Rs, Xs).

height(nil, 0).
height(t(L, _, R), H) :- height(L, HL), height(R, HR), H is max(HL, HR) + 1.

count_nodes(nil, 0).
count_nodes(t(L, _, R), N) :- count_nodes(L, NL), count_nodes(R, NR), N is NL + NR + 1.

leaves(nil, []).
leaves(t(nil, V, nil), [V]) :- !.
leaves(t(L, _, R), Ls) :- leaves(L, A), leaves(R, B), append(A, B, Ls).

mirror(nil, nil).
mirror(t(L, V, R), t(R1, V, L1)) :- mirror(L, L1), mirror(R, R1).
