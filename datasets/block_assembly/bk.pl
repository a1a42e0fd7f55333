% datasets/block_assembly/bk.pl — the block-assembly world's background knowledge B (static part).
%
% Load it together with a task's facts (block/1, material/2, color/2, shape/2, blocked/1,
% goal_heights/1; see README.md) and a rule set H (h_gt.pl, or a learned one). The same text is
% the head of every exported Popper bk.pl.

:- dynamic block/1.
:- dynamic material/2.
:- dynamic color/2.
:- dynamic shape/2.
:- dynamic blocked/1.
:- dynamic goal_heights/1.

% The 3x3 grid of sites: sRC, row R (1 = far side), column C.
site(s11). site(s12). site(s13).
site(s21). site(s22). site(s23).
site(s31). site(s32). site(s33).

% The goal anchor: the grid centre.
goal_anchor(s22).

% Cardinal neighbours: adj_h within a row, adj_v within a column (both directions).
adj_h(s11,s12). adj_h(s12,s11). adj_h(s12,s13). adj_h(s13,s12).
adj_h(s21,s22). adj_h(s22,s21). adj_h(s22,s23). adj_h(s23,s22).
adj_h(s31,s32). adj_h(s32,s31). adj_h(s32,s33). adj_h(s33,s32).
adj_v(s11,s21). adj_v(s21,s11). adj_v(s21,s31). adj_v(s31,s21).
adj_v(s12,s22). adj_v(s22,s12). adj_v(s22,s32). adj_v(s32,s22).
adj_v(s13,s23). adj_v(s23,s13). adj_v(s23,s33). adj_v(s33,s23).

% Diagonal neighbours: a distractor predicate for the learner.
diagonal_adj(s11,s22). diagonal_adj(s22,s11). diagonal_adj(s13,s22). diagonal_adj(s22,s13).
diagonal_adj(s31,s22). diagonal_adj(s22,s31). diagonal_adj(s33,s22). diagonal_adj(s22,s33).
diagonal_adj(s12,s21). diagonal_adj(s21,s12). diagonal_adj(s12,s23). diagonal_adj(s23,s12).
diagonal_adj(s21,s32). diagonal_adj(s32,s21). diagonal_adj(s23,s32). diagonal_adj(s32,s23).

% Site availability: a task's blocked/1 facts (obstacle markers in images).
free(S) :- site(S), \+ blocked(S).

% Levels, bottom (z1) to top (z4).
level(z1). level(z2). level(z3). level(z4).
succ_z(z1,z2). succ_z(z2,z3). succ_z(z3,z4).

% Constants as unary predicates.
z1(z1). z2(z2). z3(z3). z4(z4).
stone(stone). brick(brick). glass(glass). wood(wood).
red(red). green(green). blue(blue). yellow(yellow). white(white).
cube(cube). cylinder(cylinder). prism(prism).

% Lists (towers are lists of blocks bottom first; site lists, see h_gt.pl).
head([H|_],H).
tail([_|T],T).
empty([]).
