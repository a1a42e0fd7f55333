% Popper bias (clingo syntax, in its Prolog-compatible part)
max_vars(5).
max_body(3).
enable_recursion.
head_pred(f,2).
body_pred(head,2).
body_pred(empty,1).
type(f,(list,list)).
type(empty,(list,)).
direction(f,(in,out)).
direction(empty,(out,)).
body_pred(P,1):-constant(P,bool).
