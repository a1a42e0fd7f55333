% datasets/bin_sorting/objective.pl — the hand-coded objective of a bin-sorting task.
%
% objective(Groups, Bins): Groups is one list of items per count of the task's goal_counts/1,
% of that length (a bin's contents, bottom first); Bins lists their bins in the same order,
% distinct and free; no item is used twice; and every group is sorted/2 in its bin. Load after
% bk.pl, a task's facts and a rule set H.
%
% The planner uses the parts (task.json "plan"): objective_group/3 (a candidate group of a size
% in a bin), objective_bins/1 (a candidate bin list), objective/2 (the whole check).

objective(Groups, Bins) :-
    goal_counts(Ns),
    length(Ns, N), length(Bins, N), length(Groups, N),
    objective_bins(Bins),
    objective_distinct(Bins),
    objective_sizes(Groups, Ns),
    objective_disjoint(Groups),
    objective_all(Groups, Bins).

objective_group(Group, Size, Bin) :-
    length(Group, Size),
    objective_items(Group),
    objective_distinct(Group),
    sorted(Group, Bin).

objective_bins([]).
objective_bins([B|Bs]) :- free(B), objective_bins(Bs).

objective_sizes([], []).
objective_sizes([G|Gs], [N|Ns]) :- length(G, N), objective_sizes(Gs, Ns).

objective_all([], []).
objective_all([G|Gs], [B|Bs]) :- sorted(G, B), objective_all(Gs, Bs).

objective_disjoint(Groups) :- append(Groups, Items), objective_items(Items), objective_distinct(Items).

objective_items([]).
objective_items([I|Is]) :- item(I), objective_items(Is).

objective_distinct(Xs) :- sort(Xs, Set), length(Xs, N), length(Set, N).
