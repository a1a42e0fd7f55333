% datasets/block_assembly/objective.pl — the hand-coded high-level objective of a task.
%
% objective(Towers, Sites): Towers is a list of towers (each a list of blocks, bottom first),
% one per height of the task's goal_heights/1 and of that height; Sites lists their sites in the
% same order; the first tower stands at the goal anchor; the sites are distinct; no block is used
% twice; every tower satisfies tower_from(Tower, z1); and the site list, read from the last tower
% back to the first, satisfies tower_site/1. Load after bk.pl, a task's facts and a rule set H.
%
% The planner uses the parts: objective_tower/2 (a candidate tower of a height), objective_sites/1
% (a candidate site list), objective/2 (the whole check on a ground candidate).

objective(Towers, Sites) :-
    goal_heights(Hs),
    objective_heights(Towers, Hs),
    objective_sites(Sites),
    length(Sites, N), length(Towers, N),
    objective_disjoint(Towers),
    objective_all_towers(Towers).

objective_tower(Tower, Height) :-
    length(Tower, Height),
    objective_blocks(Tower),
    objective_distinct(Tower),
    tower_from(Tower, z1).

objective_sites(Sites) :-
    Sites = [First|_],
    goal_anchor(First),
    reverse(Sites, Chain),
    tower_site(Chain),
    objective_distinct(Sites).  % after tower_site/1 has bound the sites

objective_heights([], []).
objective_heights([T|Ts], [H|Hs]) :- length(T, H), objective_heights(Ts, Hs).

objective_all_towers([]).
objective_all_towers([T|Ts]) :- tower_from(T, z1), objective_all_towers(Ts).

objective_disjoint(Towers) :- append(Towers, Blocks), objective_blocks(Blocks), objective_distinct(Blocks).

objective_blocks([]).
objective_blocks([B|Bs]) :- block(B), objective_blocks(Bs).

objective_distinct(Xs) :- sort(Xs, Set), length(Xs, N), length(Set, N).
