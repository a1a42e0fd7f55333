% Atom builtins: atom_codes, atom_chars, char_code, atom_length, atom_concat,
% sub_atom/5 (enumeration order), atom_number, number_codes.
%?- atom_codes(abc, L).
%?- atom_codes(A, [0'h, 0'i]).
%?- atom_chars(abc, L).
%?- atom_chars(A, [x, y]).
%?- atom_chars(123, L).
%?- char_code(a, C).
%?- char_code(Ch, 0'Z).
%?- atom_length(hello, N).
%?- atom_length('', N).
%?- atom_length('hello world', N).
%?- atom_length(42, N).
%?- atom_concat(abc, def, X).
%?- atom_concat(X, def, abcdef).
%?- atom_concat(abc, X, abcdef).
%?- atom_concat(X, Y, abc).
%?- atom_concat(abc, 42, X).
%?- atom_concat(hello, ' world', X).
%?- sub_atom(abcde, 1, 3, A, S).
%?- sub_atom(abc, B, L, A, S).
%?- sub_atom(abcab, B, 2, A, ab).
%?- sub_atom(hello, B, _, 0, S).
%?- sub_atom(hello, 0, 1, _, S).
%?- sub_atom(abc, B, 1, A, S).
%?- atom_number('42', N).
%?- atom_number('3.14', N).
%?- atom_number('-7', N).
%?- atom_number(foo, N).
%?- atom_number(A, 12).
%?- number_codes(N, [0'4, 0'2]).
%?- number_codes(3.5, L).
%?- atom_codes(X, []), atom_length(X, N).
%?- upcase_first(hello, U).
%?- atom_chars(X, ['A', b]), atom(X).
%?- atom_concat(X, Y, ab), atom_length(X, 1).
%?- sub_atom('hello world', B, 1, _, ' ').

upcase_first(A, U) :-
    atom_chars(A, [C|Cs]), char_code(C, Code), Up is Code - 32,
    char_code(UC, Up), atom_chars(U, [UC|Cs]).
