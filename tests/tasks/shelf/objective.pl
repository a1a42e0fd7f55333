% tests/tasks/shelf/objective.pl — the objective of a shelf task.
%
% objective(Stacks, Places): one stack per size of goal_sizes/1, of that size (bottom first);
% Places lists their places in the same order, distinct and free; no box is used twice; every
% stack is pile(Stack, l1). Load after bk.pl, a task's facts and a rule set H.

objective(Stacks, Places) :-
    goal_sizes(Ns),
    length(Ns, N), length(Places, N), length(Stacks, N),
    objective_places(Places),
    objective_distinct(Places),
    objective_sizes(Stacks, Ns),
    objective_disjoint(Stacks),
    objective_all(Stacks).

objective_stack(Stack, Size) :-
    length(Stack, Size),
    objective_boxes(Stack),
    objective_distinct(Stack),
    pile(Stack, l1).

objective_places([]).
objective_places([P|Ps]) :- free(P), objective_places(Ps).

objective_sizes([], []).
objective_sizes([S|Ss], [N|Ns]) :- length(S, N), objective_sizes(Ss, Ns).

objective_all([]).
objective_all([S|Ss]) :- pile(S, l1), objective_all(Ss).

objective_disjoint(Stacks) :- append(Stacks, Boxes), objective_boxes(Boxes), objective_distinct(Boxes).

objective_boxes([]).
objective_boxes([B|Bs]) :- box(B), objective_boxes(Bs).

objective_distinct(Xs) :- sort(Xs, Set), length(Xs, N), length(Set, N).
