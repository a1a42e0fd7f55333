% datasets/bin_sorting/h_gt.pl — the ground-truth rule set H_GT of the bin-sorting world.
%
% fits(O,C): item O belongs in bin C (the bin's label is the item's category).
% sorted(T,C): the items T (bottom first) may stand in bin C: each belongs there, and none
% stands on a smaller one.

fits(O,C) :- category(O,K), label(C,K).

sorted(T,C) :- head(T,O), fits(O,C), tail(T,R), empty(R).
sorted(T,C) :- head(T,O), fits(O,C), tail(T,R), head(R,O2), not_smaller(O,O2), sorted(R,C).
