% Popper bias for anchor_neighbour/1: the anchor, cardinal neighbours and the distractor
% diagonal_adj/2.
head_pred(anchor_neighbour,1).
body_pred(goal_anchor,1).
body_pred(adj_h,2).
body_pred(adj_v,2).
body_pred(diagonal_adj,2).
type(anchor_neighbour,(site,)).
type(goal_anchor,(site,)).
type(adj_h,(site,site)).
type(adj_v,(site,site)).
type(diagonal_adj,(site,site)).
direction(anchor_neighbour,(in,)).
direction(goal_anchor,(in,)).
direction(adj_h,(in,out)).
direction(adj_v,(in,out)).
direction(diagonal_adj,(in,out)).
max_vars(2).
max_body(2).
