% datasets/bin_sorting/bk.pl — the bin-sorting world's background knowledge B (static part).
%
% Load it with a task's facts (item/1, color/2, shape/2, size/2, category/2 (not for
% distractors), blocked/1, goal_counts/1; see README.md) and a rule set H (h_gt.pl, or a learned
% one). The same text is the head of every exported Popper bk.pl.

:- dynamic item/1.
:- dynamic color/2.
:- dynamic shape/2.
:- dynamic size/2.
:- dynamic category/2.
:- dynamic blocked/1.
:- dynamic goal_counts/1.

% Six bins in two rows of three: cRC, row R (1 = far shelf), column C. Each bin is labelled with
% the category of item it takes; every category has a bin on each shelf.
bin(c11). bin(c12). bin(c13).
bin(c21). bin(c22). bin(c23).
label(c11,fruit). label(c12,tool). label(c13,toy).
label(c21,fruit). label(c22,tool). label(c23,toy).

% Bin availability: a task's blocked/1 facts (out-of-service markers in images).
free(B) :- bin(B), \+ blocked(B).

% Positions in a bin, bottom (p1) to top (p4): a bin holds four items at most.
level(p1). level(p2). level(p3). level(p4).
succ_p(p1,p2). succ_p(p2,p3). succ_p(p3,p4).

% Sizes, ordered: not_smaller(A,B) when item A is at least as large as item B.
size_rank(small,1). size_rank(medium,2). size_rank(large,3).
not_smaller(A,B) :- size(A,SA), size(B,SB), size_rank(SA,RA), size_rank(SB,RB), RA >= RB.

% Lists (a bin's contents, bottom first).
head([H|_],H).
tail([_|T],T).
empty([]).
