% above(X, Y): block X is somewhere above block Y in the same stack.
% Expected program (size 5):
%% above(A,B):-on(A,B).
%% above(A,B):-on(A,C),above(C,B).
head_pred(above,3).
body_pred(on,2).
body_pred(block,1).
type(above,(block,block)).
type(on,(block,block)).
type(block,(block,)).
enable_recursion.
max_clauses(2).
max_vars(3).
max_body(3).
