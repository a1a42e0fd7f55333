% Popper bias for tower_site/1 in one stage, as the paper learns it: list predicates, the anchor,
% site availability, the cardinal neighbour relations and the distractor diagonal_adj/2; the
% neighbour predicate is invented (enable_pi).
head_pred(tower_site,1).
body_pred(head,2).
body_pred(tail,2).
body_pred(empty,1).
body_pred(goal_anchor,1).
body_pred(free,1).
body_pred(adj_h,2).
body_pred(adj_v,2).
body_pred(diagonal_adj,2).
type(tower_site,(list,)).
type(head,(list,site)).
type(tail,(list,list)).
type(empty,(list,)).
type(goal_anchor,(site,)).
type(free,(site,)).
type(adj_h,(site,site)).
type(adj_v,(site,site)).
type(diagonal_adj,(site,site)).
direction(tower_site,(in,)).
direction(head,(in,out)).
direction(tail,(in,out)).
direction(empty,(in,)).
direction(goal_anchor,(in,)).
direction(free,(in,)).
direction(adj_h,(in,out)).
direction(adj_v,(in,out)).
direction(diagonal_adj,(in,out)).
enable_recursion.
enable_pi.
max_vars(3).
max_body(5).
max_clauses(4).
