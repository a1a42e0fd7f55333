% tests/tasks/shelf/h_gt.pl — the ground-truth rule set H_GT of the shelf world.
%
% "Heavy boxes (stone or brick) stand on the shelf board, glass on a heavy box, wood on top."
% The wood clause is injected into B after rests/2 is learned (stages.txt), never learned.

% rests(Box, Level): the level a box's material may go to.
rests(O,L) :- material(O,M), stone(M), l1(L).
rests(O,L) :- material(O,M), brick(M), l1(L).
rests(O,L) :- material(O,M), glass(M), l2(L).
rests(O,L) :- material(O,M), wood(M), l3(L).

% pile(Stack, Level): Stack (a place's boxes, bottom first) stands from Level up, each box at a
% level its material may go to.
pile(T,L) :- head(T,O), rests(O,L), tail(T,R), empty(R).
pile(T,L) :- head(T,O), rests(O,L), tail(T,R), succ_l(L,L2), pile(R,L2).
