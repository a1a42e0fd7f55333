% datasets/block_assembly/h_gt.pl — the ground-truth rule set H_GT of the block-assembly world.
%
% "Build one tower at the anchor location (grid center), and the others at allowed cardinal
% neighbor sites. Each tower is a recursive list of successor blocks and follows the material
% order: stone at z1, brick at z2, glass at z3, and wood at z4."
%
% Load after bk.pl and a task's facts. The wood clause is the prior knowledge injected into B
% (never learned); the rest are the learning targets, in the order they are learned (stages.txt).

% target_z(Block, Level): the level a block belongs at (the paper's Clause 1 and its siblings).
target_z(B,Z) :- material(B,M), stone(M), z1(Z).
target_z(B,Z) :- material(B,M), brick(M), z2(Z).
target_z(B,Z) :- material(B,M), glass(M), z3(Z).
target_z(B,Z) :- material(B,M), wood(M), z4(Z).

% tower_from(Tower, Level): Tower (a list of blocks, bottom first) stands from Level up, each
% block at its target level (the paper's Clauses 2 and 3).
tower_from(L,Z) :- head(L,H), target_z(H,Z), tail(L,R), empty(R).
tower_from(L,Z) :- head(L,H), target_z(H,Z), tail(L,R), succ_z(Z,Z2), tower_from(R,Z2).

% anchor_neighbour(Site): a cardinal (horizontal or vertical) neighbour of the goal anchor.
anchor_neighbour(S) :- adj_h(S,A), goal_anchor(A).
anchor_neighbour(S) :- adj_v(S,A), goal_anchor(A).

% tower_site(Sites): a list of tower sites, most recently built tower first, ends at the goal
% anchor and every other site is a free cardinal neighbour of the anchor.
tower_site(L) :- head(L,S), goal_anchor(S), tail(L,R), empty(R).
tower_site(L) :- head(L,S), free(S), anchor_neighbour(S), tail(L,R), tower_site(R).
