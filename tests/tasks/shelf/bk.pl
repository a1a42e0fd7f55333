% tests/tasks/shelf/bk.pl — the shelf world's background knowledge B (static part).
%
% Load it with a task's facts (box/1, color/2, shape/2, material/2 (not for distractors),
% blocked/1, goal_sizes/1) and a rule set H (h_gt.pl, or a learned one).

:- dynamic box/1.
:- dynamic color/2.
:- dynamic shape/2.
:- dynamic material/2.
:- dynamic blocked/1.
:- dynamic goal_sizes/1.

% One row of four places, s1 (left) to s4 (right).
place(s1). place(s2). place(s3). place(s4).
next_to(s1,s2). next_to(s2,s1). next_to(s2,s3). next_to(s3,s2). next_to(s3,s4). next_to(s4,s3).

% Place availability: a task's blocked/1 facts (obstacle markers in images).
free(P) :- place(P), \+ blocked(P).

% Levels of a place's stack, bottom (l1) to top (l3).
level(l1). level(l2). level(l3).
succ_l(l1,l2). succ_l(l2,l3).

% Constants as unary predicates.
l1(l1). l2(l2). l3(l3).
stone(stone). brick(brick). glass(glass). wood(wood).
red(red). green(green). blue(blue). yellow(yellow). white(white).
cube(cube). cylinder(cylinder). prism(prism).

% Lists (a place's stack, bottom first).
head([H|_],H).
tail([_|T],T).
empty([]).
