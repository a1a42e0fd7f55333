% Numeric list predicates, sets, flatten, member/memberchk.
%?- sum_list([1,2,3], S).
%?- sum_list([1,2.5], S).
%?- sum_list([], S).
%?- sumlist([4,5], S).
%?- max_list([3,1,4,1,5], M).
%?- min_list([3,1,4,1,5], M).
%?- max_list([], M).
%?- max_list([1,2.0,2], M).
%?- list_to_set([a,b,a,c,b], S).
%?- list_to_set([1,1.0,1], S).
%?- numlist(1, 5, L).
%?- numlist(3, 3, L).
%?- numlist(5, 1, L).
%?- flatten([1,[2,[3,4]],[],[[5]]], F).
%?- flatten(a, F).
%?- max_member(M, [b,f(a),3,a]).
%?- min_member(M, [b,f(a),3,a]).
%?- member(X, [a,b,c]).
%?- member(b, [a,b,c,b]).
%?- member(f(X), [g(1), f(2), f(3)]).
%?- memberchk(f(X), [g(1), f(2), f(3)]).
%?- memberchk(z, [a,b]).
%?- member(X, [a|T]), !.
