// strata's Prolog library: list predicates (SWI-Prolog's library(lists) and library(apply),
// written to give the same answers in the same order), all-solutions predicates, and wrappers
// that give nondeterministic modes to C++ builtins. A user program that defines one of these
// predicates replaces it.
#include "machine.hpp"

namespace strata::logic {

const char* const kLibraryText = R"PL(
append([], L, L).
append([H|T], L, [H|R]) :- append(T, L, R).
append(Ls, L) :- '$append_'(Ls, L).
'$append_'([], []).
'$append_'([L|Ls], As) :- append(L, Ws, As), '$append_'(Ls, Ws).

member(El, [H|T]) :- '$member_'(T, El, H).
'$member_'(_, El, El).
'$member_'([H|T], El, _) :- '$member_'(T, El, H).

reverse(Xs, Ys) :- '$reverse'(Xs, Ys, [], Ys).
'$reverse'([], [], Ys, Ys).
'$reverse'([X|Xs], [_|Bound], Rs, Ys) :- '$reverse'(Xs, Bound, [X|Rs], Ys).

nth0(I, L, E) :- integer(I), !, I >= 0, '$nth'(I, L, E).
nth0(I, L, E) :- var(I), !, '$nth_gen'(L, E, 0, I).
nth0(I, _, _) :- throw(error(type_error(integer, I), context(nth0/3, _))).
nth1(I, L, E) :- integer(I), !, I >= 1, I0 is I-1, '$nth'(I0, L, E).
nth1(I, L, E) :- var(I), !, '$nth_gen'(L, E, 1, I).
nth1(I, _, _) :- throw(error(type_error(integer, I), context(nth1/3, _))).
'$nth'(0, [E|_], E) :- !.
'$nth'(I, [_|T], E) :- I1 is I-1, '$nth'(I1, T, E).
'$nth_gen'([E|_], E, B, B).
'$nth_gen'([_|T], E, B0, B) :- B1 is B0+1, '$nth_gen'(T, E, B1, B).

last([X|Xs], Last) :- '$last_'(Xs, X, Last).
'$last_'([], Last, Last).
'$last_'([X|Xs], _, Last) :- '$last_'(Xs, X, Last).

length(L, N) :- '$list_skel'(L, K, T), '$length_'(T, K, L, N).
'$length_'(T, K, _, N) :- T == [], !, N = K.
'$length_'(T, K, _, N) :- var(T), var(N), !, '$length3'(T, K, N).
'$length_'(_, _, L, N) :- '$length'(L, N).
'$length3'([], N, N).
'$length3'([_|T], N0, N) :- N1 is N0+1, '$length3'(T, N1, N).
proper_length(L, N) :- is_list(L), length(L, N).

select(X, [Head|Tail], Rest) :- '$select3_'(Tail, Head, X, Rest).
'$select3_'(Tail, Head, Head, Tail).
'$select3_'([Head2|Tail], Head, X, [Head|Rest]) :- '$select3_'(Tail, Head2, X, Rest).
selectchk(X, L, R) :- select(X, L, R), !.
select(X, Xs, Y, Ys) :- '$select4_'(Xs, X, Y, Ys).
'$select4_'([X|T], X, Y, [Y|T]).
'$select4_'([H|T], X, Y, [H|T2]) :- '$select4_'(T, X, Y, T2).

permutation(Xs, Ys) :-
    ( is_list(Xs) -> length(Xs, N), length(Ys, N)
    ; is_list(Ys) -> length(Ys, N), length(Xs, N)
    ; true ),
    '$perm'(Xs, Ys).
'$perm'([], []).
'$perm'(List, [First|Perm]) :- select(First, List, Rest), '$perm'(Rest, Perm).

subtract([], _, []) :- !.
subtract([E|T], D, R) :- memberchk(E, D), !, subtract(T, D, R).
subtract([H|T], D, [H|R]) :- subtract(T, D, R).
intersection([], _, []) :- !.
intersection([X|T], L, Intersect) :- memberchk(X, L), !, Intersect = [X|R], intersection(T, L, R).
intersection([_|T], L, R) :- intersection(T, L, R).
union([], L, L) :- !.
union([H|T], L, R) :- memberchk(H, L), !, union(T, L, R).
union([H|T], L, [H|R]) :- union(T, L, R).
delete([], _, []).
delete([Elem|Tail], Del, Result) :-
    ( \+ Elem \= Del -> delete(Tail, Del, Result)
    ; Result = [Elem|Tail1], delete(Tail, Del, Tail1) ).
exclude(_, [], []).
exclude(P, [X|Xs], R) :- ( call(P, X) -> R = R1 ; R = [X|R1] ), exclude(P, Xs, R1).
include(_, [], []).
include(P, [X|Xs], R) :- ( call(P, X) -> R = [X|R1] ; R = R1 ), include(P, Xs, R1).
partition(_, [], [], []).
partition(P, [H|T], I, E) :-
    ( call(P, H) -> I = [H|I1], E = E1 ; I = I1, E = [H|E1] ),
    partition(P, T, I1, E1).

maplist(_, []).
maplist(G, [X|Xs]) :- call(G, X), maplist(G, Xs).
maplist(_, [], []).
maplist(G, [X|Xs], [Y|Ys]) :- call(G, X, Y), maplist(G, Xs, Ys).
maplist(_, [], [], []).
maplist(G, [X|Xs], [Y|Ys], [Z|Zs]) :- call(G, X, Y, Z), maplist(G, Xs, Ys, Zs).
maplist(_, [], [], [], []).
maplist(G, [X|Xs], [Y|Ys], [Z|Zs], [W|Ws]) :- call(G, X, Y, Z, W), maplist(G, Xs, Ys, Zs, Ws).
maplist(_, [], [], [], [], []).
maplist(G, [X|Xs], [Y|Ys], [Z|Zs], [W|Ws], [V|Vs]) :- call(G, X, Y, Z, W, V), maplist(G, Xs, Ys, Zs, Ws, Vs).
foldl(G, L, V0, V) :- '$foldl'(L, G, V0, V).
'$foldl'([], _, V, V).
'$foldl'([X|Xs], G, V0, V) :- call(G, X, V0, V1), '$foldl'(Xs, G, V1, V).
foldl(G, L1, L2, V0, V) :- '$foldl'(L1, L2, G, V0, V).
'$foldl'([], [], _, V, V).
'$foldl'([X|Xs], [Y|Ys], G, V0, V) :- call(G, X, Y, V0, V1), '$foldl'(Xs, Ys, G, V1, V).
foldl(G, L1, L2, L3, V0, V) :- '$foldl'(L1, L2, L3, G, V0, V).
'$foldl'([], [], [], _, V, V).
'$foldl'([X|Xs], [Y|Ys], [Z|Zs], G, V0, V) :- call(G, X, Y, Z, V0, V1), '$foldl'(Xs, Ys, Zs, G, V1, V).

max_list([H|T], M) :- '$max_list'(T, H, M).
'$max_list'([], M, M).
'$max_list'([H|T], M0, M) :- M1 is max(M0, H), '$max_list'(T, M1, M).
min_list([H|T], M) :- '$min_list'(T, H, M).
'$min_list'([], M, M).
'$min_list'([H|T], M0, M) :- M1 is min(M0, H), '$min_list'(T, M1, M).
max_member(Max, [H|T]) :- '$max_member'(T, H, Max).
'$max_member'([], M, M).
'$max_member'([H|T], M0, M) :- ( H @> M0 -> M1 = H ; M1 = M0 ), '$max_member'(T, M1, M).
min_member(Min, [H|T]) :- '$min_member'(T, H, Min).
'$min_member'([], M, M).
'$min_member'([H|T], M0, M) :- ( H @< M0 -> M1 = H ; M1 = M0 ), '$min_member'(T, M1, M).
list_to_set(L, S) :- '$lts'(L, [], S).
'$lts'([], _, []).
'$lts'([H|T], Seen, R) :- ( '$memberchk_eq'(H, Seen) -> R = R1 ; R = [H|R1] ), '$lts'(T, [H|Seen], R1).
'$memberchk_eq'(X, [Y|Ys]) :- ( X == Y -> true ; '$memberchk_eq'(X, Ys) ).
flatten(List, Flat) :- '$flatten'(List, [], Flat0), !, Flat = Flat0.
'$flatten'(Var, Tl, [Var|Tl]) :- var(Var), !.
'$flatten'([], Tl, Tl) :- !.
'$flatten'([Hd|Tl], Tail, List) :- !, '$flatten'(Hd, FlatHeadTail, List), '$flatten'(Tl, Tail, FlatHeadTail).
'$flatten'(NonList, Tl, [NonList|Tl]).
nextto(X, Y, [X,Y|_]).
nextto(X, Y, [_|Zs]) :- nextto(X, Y, Zs).
pairs_keys_values([], [], []).
pairs_keys_values([K-V|T], [K|Ks], [V|Vs]) :- pairs_keys_values(T, Ks, Vs).
pairs_keys([], []).
pairs_keys([K-_|T], [K|Ks]) :- pairs_keys(T, Ks).
pairs_values([], []).
pairs_values([_-V|T], [V|Vs]) :- pairs_values(T, Vs).
list_to_ord_set(L, S) :- sort(L, S).
ord_union(A, B, C) :- append(A, B, L), sort(L, C).
ord_subtract(A, B, C) :- subtract(A, B, C).
ord_intersection(A, B, C) :- intersection(A, B, C).
ord_memberchk(X, L) :- memberchk(X, L).
ord_insert(S, E, S2) :- ord_union(S, [E], S2).
ord_add_element(S, E, S2) :- ord_union(S, [E], S2).
ord_del_element(S, E, S2) :- ord_subtract(S, [E], S2).
ord_subset(A, B) :- subtract(A, B, []).
sumlist(L, S, _) :- sum_list(L, S).
subsumes_term(General, Specific) :-
    \+ \+ ( term_variables(Specific, SV1), General = Specific, term_variables(SV1, SV2), SV1 == SV2 ).

predsort(P, L, Sorted) :- length(L, N), '$predsort'(P, N, L, _, Sorted1), !, Sorted = Sorted1.
'$predsort'(P, 2, [X1,X2|L], L, R) :- !, call(P, Delta, X1, X2), '$sort2'(Delta, X1, X2, R).
'$predsort'(_, 1, [X|L], L, [X]) :- !.
'$predsort'(_, 0, L, L, []) :- !.
'$predsort'(P, N, L1, L3, R) :-
    N1 is N // 2, plus(N1, N2, N),
    '$predsort'(P, N1, L1, L2, R1), '$predsort'(P, N2, L2, L3, R2),
    '$predmerge'(P, R1, R2, R).
'$sort2'(<, X1, X2, [X1,X2]).
'$sort2'(=, X1, _, [X1]).
'$sort2'(>, X1, X2, [X2,X1]).
'$predmerge'(_, [], R, R) :- !.
'$predmerge'(_, R, [], R) :- !.
'$predmerge'(P, [H1|T1], [H2|T2], Result) :-
    call(P, Delta, H1, H2), !, '$predmerge_'(Delta, P, H1, H2, T1, T2, Result).
'$predmerge_'(<, P, H1, H2, T1, T2, [H1|R]) :- '$predmerge'(P, T1, [H2|T2], R).
'$predmerge_'(=, P, H1, _, T1, T2, [H1|R]) :- '$predmerge'(P, T1, T2, R).
'$predmerge_'(>, P, H1, H2, T1, T2, [H2|R]) :- '$predmerge'(P, [H1|T1], T2, R).

once(G) :- call(G), !.
ignore(G) :- ( call(G) -> true ; true ).
forall(C, A) :- \+ ( call(C), \+ call(A) ).
_ ^ G :- call(G).
apply(G, Args) :- G =.. L0, append(L0, Args, L1), G1 =.. L1, call(G1).
initialization(G) :- call(G).
initialization(G, _) :- call(G).
module(_, _).
setup_call_cleanup(S, G, C) :-
    once(S),
    catch(G, E, true),
    ignore(C),
    ( nonvar(E) -> throw(E) ; true ).
call_cleanup(G, C) :- setup_call_cleanup(true, G, C).

aggregate_all(count, G, C) :- !, findall(x, G, L), length(L, C).
aggregate_all(count(T), G, C) :- !, findall(T, G, L), length(L, C).
aggregate_all(sum(E), G, S) :- !, findall(E, G, L), sum_list(L, S).
aggregate_all(max(E), G, M) :- !, findall(E, G, L), L = [_|_], '$agg_max'(L, M).
aggregate_all(min(E), G, M) :- !, findall(E, G, L), L = [_|_], '$agg_min'(L, M).
aggregate_all(max(E, W), G, max(M, MW)) :- !, findall(E-W, G, L), L = [H|T], '$agg_maxw'(T, H, M-MW).
aggregate_all(min(E, W), G, min(M, MW)) :- !, findall(E-W, G, L), L = [H|T], '$agg_minw'(T, H, M-MW).
aggregate_all(bag(T), G, L) :- !, findall(T, G, L).
aggregate_all(set(T), G, S) :- !, findall(T, G, L), sort(L, S).
aggregate_all(Spec, _, _) :- throw(error(domain_error(aggregate_spec, Spec), context(aggregate_all/3, _))).
'$agg_max'(L, M) :- '$all_numbers'(L), !, max_list(L, M).
'$agg_max'(L, M) :- max_member(M, L).
'$agg_min'(L, M) :- '$all_numbers'(L), !, min_list(L, M).
'$agg_min'(L, M) :- min_member(M, L).
'$all_numbers'([]).
'$all_numbers'([X|Xs]) :- number(X), '$all_numbers'(Xs).
'$agg_maxw'([], M, M).
'$agg_maxw'([E-W|T], E0-W0, M) :- ( E > E0 -> '$agg_maxw'(T, E-W, M) ; '$agg_maxw'(T, E0-W0, M) ).
'$agg_minw'([], M, M).
'$agg_minw'([E-W|T], E0-W0, M) :- ( E < E0 -> '$agg_minw'(T, E-W, M) ; '$agg_minw'(T, E0-W0, M) ).

bagof(T, G, L) :-
    '$free_vars'(T-G, G1, W),
    ( W == [] -> findall(T, G1, L), L \== []
    ; findall(W-T, G1, Pairs), Pairs \== [], keysort(Pairs, Sorted), '$bagof_groups'(Sorted, W, L) ).
'$bagof_groups'(Pairs, W, L) :-
    '$bagof_split'(Pairs, K, Items, Rest),
    ( W = K, L = Items ; Rest \== [], '$bagof_groups'(Rest, W, L) ).
setof(T, G, S) :- bagof(T, G, L), sort(L, S).

atom_concat(A, B, C) :-
    ( nonvar(A), nonvar(B) -> '$atom_concat'(A, B, C)
    ; var(C) -> throw(error(instantiation_error, context(atom_concat/3, _)))
    ; '$atom_splits'(C, Pairs), member(A-B, Pairs) ).
sub_atom(Atom, B, L, A, Sub) :-
    ( var(Atom) -> throw(error(instantiation_error, context(sub_atom/5, _))) ; true ),
    '$sub_atoms'(Atom, Sub, List), member(s(B, L, A, Sub), List).
arg(N, T, A) :- integer(N), !, '$arg'(N, T, A).
arg(N, T, A) :- var(N), !, functor(T, _, Ar), between(1, Ar, N), '$arg'(N, T, A).
arg(N, _, _) :- throw(error(type_error(integer, N), context(arg/3, _))).

retract(C) :- '$clause_parts'(C, H, B), '$clause_refs'(H, Refs), member(R, Refs), '$clause_term'(R, H, B), '$erase'(R).
clause(H, B) :- '$clause_refs'(H, Refs), member(R, Refs), '$clause_term'(R, H, B).
'$clause_parts'(C, H, B) :- nonvar(C), C = (H :- B), !.
'$clause_parts'(H, H, true).
current_op(P, T, N) :- atom(N), !, '$op_list'(N, L), member(P-T, L).
current_op(P, T, N) :- member(N, [':-', '-->', '?-', ';', '|', '->', '*->', ',', '\\+', '=', '\\=', '==', '\\==',
    '@<', '@>', '@=<', '@>=', '=..', is, '=:=', '=\\=', '<', '>', '=<', '>=', ':', '+', '-', '/\\', '\\/', xor,
    '*', '/', '//', mod, rem, '<<', '>>', div, '**', '^', '\\', '::', dynamic, discontiguous, table]),
    '$op_list'(N, L), member(P-T, L).
portray_clause(C) :- \+ \+ ( numbervars(C, 0, _), print(C), write('.'), nl ).
listing(Name/Arity) :- !, functor(H, Name, Arity), forall(clause(H, B), ( B == true -> portray_clause(H) ; portray_clause((H :- B)) )).
must_be(Type, X) :- '$must_be'(Type, X).
'$must_be'(_, X) :- var(X), !, throw(error(instantiation_error, _)).
'$must_be'(integer, X) :- !, ( integer(X) -> true ; throw(error(type_error(integer, X), _)) ).
'$must_be'(atom, X) :- !, ( atom(X) -> true ; throw(error(type_error(atom, X), _)) ).
'$must_be'(callable, X) :- !, ( callable(X) -> true ; throw(error(type_error(callable, X), _)) ).
'$must_be'(list, X) :- !, ( is_list(X) -> true ; throw(error(type_error(list, X), _)) ).
'$must_be'(positive_integer, X) :- !, ( integer(X) -> ( X > 0 -> true ; throw(error(type_error(positive_integer, X), _)) ) ; throw(error(type_error(integer, X), _)) ).
'$must_be'(nonneg, X) :- !, ( integer(X) -> ( X >= 0 -> true ; throw(error(type_error(nonneg, X), _)) ) ; throw(error(type_error(integer, X), _)) ).
'$must_be'(boolean, X) :- !, ( (X == true ; X == false) -> true ; throw(error(type_error(boolean, X), _)) ).
'$must_be'(_, _).

dcg_translate_rule((H --> B), (H1 :- B1)) :- '$dcg_nt'(H, S0, S, H1), '$dcg_body'(B, S0, S, B1).
'$dcg_nt'(H, S0, S, H1) :- H =.. L, append(L, [S0, S], L1), H1 =.. L1.
'$dcg_body'(V, S0, S, phrase(V, S0, S)) :- var(V), !.
'$dcg_body'((A, B), S0, S, (A1, B1)) :- !, '$dcg_body'(A, S0, S1, A1), '$dcg_body'(B, S1, S, B1).
'$dcg_body'((A ; B), S0, S, (A1 ; B1)) :- !, '$dcg_body'(A, S0, S, A1), '$dcg_body'(B, S0, S, B1).
'$dcg_body'((A -> B), S0, S, (A1 -> B1)) :- !, '$dcg_body'(A, S0, S1, A1), '$dcg_body'(B, S1, S, B1).
'$dcg_body'(\+ A, S0, S, (\+ A1, S0 = S)) :- !, '$dcg_body'(A, S0, _, A1).
'$dcg_body'({G}, S0, S, (G, S0 = S)) :- !.
'$dcg_body'(!, S0, S, (!, S0 = S)) :- !.
'$dcg_body'([], S0, S, S0 = S) :- !.
'$dcg_body'(L, S0, S, S0 = L1) :- is_list(L), !, append(L, S, L1).
'$dcg_body'(call(G), S0, S, call(G, S0, S)) :- !.
'$dcg_body'(NT, S0, S, G) :- '$dcg_nt'(NT, S0, S, G).
phrase(G, L) :- phrase(G, L, []).
phrase(G, L, R) :- '$dcg_body'(G, S0, S, Goal), S0 = L, S = R, call(Goal).
)PL";

void Machine::load_library() {
  consult(kLibraryText, "<strata library>");
  for (auto& p : preds_)
    if (p && p->kind == PredKind::User && !p->clauses->empty()) p->library = true;
}

}  // namespace strata::logic
