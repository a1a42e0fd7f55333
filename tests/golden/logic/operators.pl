% Standard and user operators, and how answers with operator terms print.
%?- X = (a :- b, c).
%?- X = - 1.
%?- X = -(1).
%?- X = -1.
%?- X = 1 - -1.
%?- X = 1 - (-(1)).
%?- X = f(-).
%?- X = [a|b].
%?- X = 'hello world'.
%?- X = {a}.
%?- X = {a, b}.
%?- X = -(a).
%?- X = -(-(a)).
%?- X = - (- 1).
%?- X = 1 + 2 * 3.
%?- X = (1 + 2) * 3.
%?- X = 1 - (2 - 3).
%?- X = (1 - 2) - 3.
%?- X = 2 ** -1.
%?- X = 2 ^ 3 ^ 4.
%?- X = (2 ^ 3) ^ 4.
%?- X = a : b : c.
%?- X = (a , b).
%?- X = f((a, b)).
%?- X = f((a :- b)).
%?- X = [(a :- b)].
%?- X = (a ; b -> c).
%?- X = (a -> b ; c).
%?- X = (\+ a).
%?- X = (\+ (a, b)).
%?- X = f(;).
%?- X = f(',').
%?- X = (+).
%?- X = f(+, -, *).
%?- X = [-].
%?- X = 'don''t'.
%?- X = 'A'.
%?- X = aB.
%?- X = [].
%?- X = '/*'.
%?- X = f('$x').
%?- X = 1 * (-1).
%?- X = 1 * (- 1).
%?- X = (a = b).
%?- X = ((a = b) = c).
%?- X = (p :- q ; r).
%?- X = (:- a).
%?- X = f(:-).
%?- X = - (2.5).
%?- X = 3 - -2.5.
%?- X = a- (-).
%?- X = (a likes b).
%?- X = (ann likes bob and carl).
%?- X = (not (not a)).
%?- X = (a ===> b ===> c).
%?- X = f(a likes b).
%?- X = [a likes b, c].
%?- X = (done !).
%?- X = (- (a likes b)).
%?- likes(ann, Who).
%?- friend(F).
%?- rule(R), R = (H :- B).
%?- X = (a likes b), X =.. L.
%?- op(700, xfx, ~~>), X =.. [~~>, a, b].

:- op(700, xfx, likes).
:- op(650, xfy, and).
:- op(900, fy, not).
:- op(750, xfy, ===>).
:- op(200, xf, !).

ann likes bob.
ann likes (carl and dave).

% 'ann likes bob' is the term likes(ann, bob): these facts define likes/2.
friend(F) :- ann likes F.

rule((ok :- a, b)).
