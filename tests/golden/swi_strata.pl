% swi_strata.pl -- the strata CLI contract (`prove`, `check`) implemented on
% SWI-Prolog. Used by generate_expected.sh (plain `prove FILE GOAL`, no
% options) to produce the golden answers, and by fake_strata.sh to exercise
% run_golden.sh and the hostile runner before the real CLI exists.
%
%   swipl -q swi_strata.pl prove [OPTIONS] FILE GOAL
%   swipl -q swi_strata.pl check FILE...
%
% Exit codes as in the contract: 0 = at least one answer (or check ok),
% 1 = no answer, 2 = error. Never needed at test time.

:- module(swi_strata, []).
:- initialization(main, main).

:- dynamic load_error/0.

:- multifile user:message_hook/3.
user:message_hook(Term, error, _) :-
    assertz(swi_strata:load_error),
    report_load_error(Term),
    fail.

% Parse errors in the contract's shape (SWI still prints its own message).
report_load_error(error(syntax_error(Msg), file(File, Line, Col, _))) :- !,
    format(user_error, "~w:~w:~w: error: syntax error: ~w~n", [File, Line, Col, Msg]).
report_load_error(error(syntax_error(Msg), stream(_, Line, Col, _))) :- !,
    nb_getval(swi_strata_file, File),
    format(user_error, "~w:~w:~w: error: syntax error: ~w~n", [File, Line, Col, Msg]).
report_load_error(Term) :-
    format(user_error, "error: ~q~n", [Term]).

main :-
    current_prolog_flag(argv, Argv),
    catch(cli(Argv), E, (report(E), halt(2))).

cli([check|Files]) :- !,
    Files \== [],
    forall(member(F, Files), load(F)),
    (   load_error -> halt(2) ; halt(0) ).
cli([prove|Args]) :- !,
    options(Args, Opts, [File, Text]),
    load(File),
    (   load_error -> halt(2) ; true ),
    (   Text == '' -> throw(strata(empty_goal)) ; true ),
    term_string(Goal, Text, [module(user)]),
    apply_memory(Opts),
    nb_setval(swi_strata_count, 0),
    (   memberchk(max_answers(Max), Opts) -> true ; Max = inf ),
    catch(answers(Goal, Opts, Max), E, (flush_output, report(E), halt(2))),
    nb_getval(swi_strata_count, N),
    (   N > 0 -> halt(0) ; halt(1) ).
cli(_) :-
    format(user_error, "usage: strata prove [OPTIONS] FILE GOAL | strata check FILE...~n", []),
    halt(2).

options(['--max-depth', N|T], [max_depth(V)|O], R) :- !, number_opt(N, V), options(T, O, R).
options(['--max-steps', N|T], [max_steps(V)|O], R) :- !, number_opt(N, V), options(T, O, R).
options(['--timeout', N|T], [timeout(V)|O], R) :- !, number_opt(N, V), options(T, O, R).
options(['--max-memory', N|T], [max_memory(V)|O], R) :- !, number_opt(N, V), options(T, O, R).
options(['--max-answers', N|T], [max_answers(V)|O], R) :- !, number_opt(N, V), options(T, O, R).
options([A|_], _, _) :- sub_atom(A, 0, _, _, '--'), !, throw(strata(bad_option(A))).
options(R, [], R) :- length(R, 2), !.
options(_, _, _) :- throw(strata(usage)).

number_opt(A, V) :- atom_number(A, V), V > 0, !.
number_opt(A, _) :- throw(strata(bad_number(A))).

load(File) :-
    (   exists_directory(File) -> throw(strata(is_directory(File))) ; true ),
    (   exists_file(File) -> true ; throw(strata(no_such_file(File))) ),
    nb_setval(swi_strata_file, File),
    no_nul_bytes(File),
    user:consult(File).

% SWI accepts NUL bytes in quoted atoms; the contract rejects them.
no_nul_bytes(File) :-
    size_file(File, Size),
    (   Size < 10000000,
        read_file_to_codes(File, Codes, [type(binary)]),
        nth1(I, Codes, 0)
    ->  format(user_error, "~w:~w:1: error: NUL byte in source~n", [File, I]),
        assertz(load_error)
    ;   true ).

apply_memory(Opts) :-
    (   memberchk(max_memory(MB), Opts)
    ->  Bytes is MB*1024*1024, set_prolog_flag(stack_limit, Bytes)
    ;   true ).

answers(Goal, Opts, Max) :-
    wrap(Opts, user:Goal, Wrapped),
    % --timeout is enforced by fake_strata.sh (SWI's alarms make halt/1 hang).
    forall(Wrapped, answer(Goal, Max)).

% Throw 'stop' once --max-answers answers were printed.
answer(Goal, Max) :-
    print(Goal), nl, flush_output,
    nb_getval(swi_strata_count, C0), C is C0+1, nb_setval(swi_strata_count, C),
    (   Max \== inf, C >= Max -> halt(0) ; true ).

wrap([], G, G).
wrap([max_depth(D)|T], G0, G) :- !,
    wrap(T, (call_with_depth_limit(G0, D, R),
             (R == depth_limit_exceeded -> throw(strata(depth(D))) ; true)), G).
wrap([max_steps(S)|T], G0, G) :- !,
    wrap(T, (call_with_inference_limit(G0, S, R),
             (R == inference_limit_exceeded -> throw(strata(steps(S))) ; true)), G).
wrap([_|T], G0, G) :- wrap(T, G0, G).

report(strata(depth(D))) :- !, format(user_error, "error: proof depth limit (~w) exceeded~n", [D]).
report(strata(steps(S))) :- !, format(user_error, "error: inference step limit (~w) exceeded~n", [S]).
report(strata(time(S))) :- !, format(user_error, "error: time limit (~w s) exceeded~n", [S]).
report(error(resource_error(_), _)) :- !, format(user_error, "error: memory limit exceeded (stack overflow)~n", []).
report(strata(empty_goal)) :- !, format(user_error, "error: empty goal~n", []).
report(strata(no_such_file(F))) :- !, format(user_error, "error: ~w: no such file~n", [F]).
report(strata(is_directory(F))) :- !, format(user_error, "error: ~w: is a directory~n", [F]).
report(strata(E)) :- !, format(user_error, "error: ~q~n", [E]).
report(error(syntax_error(M), _)) :- !, format(user_error, "error: syntax error in goal: ~w~n", [M]).
report(E) :- format(user_error, "error: uncaught exception: ~q~n", [E]).
