% Popper bias for tower_site/1: list predicates, the anchor, site availability free/1 and the
% learned anchor_neighbour/1.
head_pred(tower_site,1).
body_pred(head,2).
body_pred(tail,2).
body_pred(empty,1).
body_pred(goal_anchor,1).
body_pred(free,1).
body_pred(anchor_neighbour,1).
type(tower_site,(list,)).
type(head,(list,site)).
type(tail,(list,list)).
type(empty,(list,)).
type(goal_anchor,(site,)).
type(free,(site,)).
type(anchor_neighbour,(site,)).
direction(tower_site,(in,)).
direction(head,(in,out)).
direction(tail,(in,out)).
direction(empty,(in,)).
direction(goal_anchor,(in,)).
direction(free,(in,)).
direction(anchor_neighbour,(in,)).
enable_recursion.
max_vars(3).
max_body(5).
max_clauses(2).
