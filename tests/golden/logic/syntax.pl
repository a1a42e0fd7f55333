/* Reader coverage: comments of both kinds, quoted atoms with escapes,
   number notations (0'c, 0x, 0o, 0b, exponents), layout inside terms. */
%?- comment_ok(X).
%?- quoted(X).
%?- atom_length('it''s', N).
%?- atom_codes('a\nb', C).
%?- atom_codes('tab\there', C).
%?- X = 'a\\b', atom_length(X, N).
%?- X = 0'a.
%?- X = 0'''.
%?- X = 0'\\.
%?- X = 0x1F.
%?- X = 0o17.
%?- X = 0b1011.
%?- X = 1.5e3.
%?- X = 12.0e-2.
%?- X = 'Hello'.
%?- multi_line(X).
%?- atom(-).
%?- X = 'x\x41\y'.
%?- special(X).
%?- X == 'a b', X = 'a b'.
%?- atom_codes(A, [0'\\, 0'n]).

comment_ok(yes). % a trailing line comment
comment_ok(/* inline */ also).

quoted('hello world').
quoted('with ''quotes''').
quoted('UPPER').
quoted([]).
quoted('').
quoted(a1_b2).

multi_line(
    f(a,
      b)  % comment inside a term
).

special(X) :- member(X, [+, -, *, /, '|', '.', ;, !, [], {}, ',']).

