% If-then-else, if-then without else, nested conditionals, disjunction order.
%?- ( 1 < 2 -> X = yes ; X = no ).
%?- ( 1 > 2 -> X = yes ; X = no ).
%?- ( 1 > 2 -> X = yes ).
%?- ( member(X, [a,b,c]) -> true ; X = none ).
%?- ( member(X, [a,b]) ; X = c ).
%?- ( X = 1 ; X = 2 ), ( Y = a ; Y = b ).
%?- sign_of(-3, S).
%?- sign_of(0, S).
%?- sign_of(8, S).
%?- grade(95, G).
%?- grade(75, G).
%?- grade(10, G).
%?- ( fail ; fail ; X = third ).
%?- ( true ; X = second ).
%?- ( (X = 1 ; X = 2) -> Y = X ; Y = 0 ).
%?- ( \+ fail -> R = negated ; R = not_negated ).
%?- member(X, [1,2,3,4]), ( X mod 2 =:= 0 -> T = even ; T = odd ).
%?- ( fail -> X = a ; fail -> X = b ; X = c ).

sign_of(X, S) :- ( X < 0 -> S = neg ; X =:= 0 -> S = zero ; S = pos ).

grade(Score, G) :-
    (   Score >= 90 -> G = a
    ;   Score >= 70 -> G = b
    ;   Score >= 50 -> G = c
    ;   G = f
    ).
