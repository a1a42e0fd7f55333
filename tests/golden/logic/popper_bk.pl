% Popper-style background knowledge over lists (head/tail/empty/...) and
% programs of the shape Popper learns, run on examples.
%?- head([a,b,c], H).
%?- tail([a,b,c], T).
%?- empty([]).
%?- empty([a]).
%?- f([1,2,3], X).
%?- f([], X).
%?- last_el([a,b,c], X).
%?- droplast([a,b,c], X).
%?- my_len([a,b,c,d], N).
%?- has_even([1,3,4]).
%?- has_even([1,3,5]).
%?- all_pos_examples_covered.
%?- no_neg_examples_covered.
%?- findall(X-Y, pos(f(X, Y)), L).
%?- findall(E, (neg(E), call(E)), Covered).
%?- sorted([1,2,2,5]).
%?- sorted([3,1]).
%?- element([a,b,c], X).
%?- cons(a, [b], L).
%?- succ_bk(3, X).
%?- reverse_learned([1,2,3], R).

% Background knowledge.
head([H|_], H).
tail([_|T], T).
empty([]).
cons(H, T, [H|T]).
element([X|_], X).
element([_|T], X) :- element(T, X).
even(X) :- integer(X), 0 is X mod 2.
odd(X) :- integer(X), 1 is X mod 2.
zero(0).
one(1).
succ_bk(X, Y) :- integer(X), Y is X + 1.
increment(X, Y) :- Y is X + 1.

% Learned: f(A,B) :- tail(A,C), head(C,B).  (second element)
f(A, B) :- tail(A, C), head(C, B).

% Learned recursive programs.
last_el(A, B) :- tail(A, C), empty(C), head(A, B).
last_el(A, B) :- tail(A, C), last_el(C, B).

droplast(A, B) :- tail(A, C), empty(C), empty(B).
droplast(A, B) :- head(A, H), tail(A, T), droplast(T, T1), cons(H, T1, B).

my_len(A, B) :- empty(A), zero(B).
my_len(A, B) :- tail(A, C), my_len(C, D), increment(D, B).

has_even(A) :- head(A, B), even(B).
has_even(A) :- tail(A, C), has_even(C).

sorted(A) :- tail(A, B), empty(B).
sorted(A) :- empty(A).
sorted(A) :- head(A, X), tail(A, T), head(T, Y), X =< Y, sorted(T).

reverse_learned(A, B) :- rev_acc(A, [], B).
rev_acc(A, Acc, Acc) :- empty(A).
rev_acc(A, Acc, B) :- head(A, H), tail(A, T), cons(H, Acc, Acc1), rev_acc(T, Acc1, B).

% Examples, as Popper's exs.pl.
pos(f([1,2,3], 2)).
pos(f([a,b], b)).
pos(f([x,y,z,w], y)).
neg(f([1,2,3], 1)).
neg(f([a], a)).
neg(f([q,r], q)).

all_pos_examples_covered :- forall(pos(E), call(E)).
no_neg_examples_covered :- \+ (neg(E), call(E)).
