bad(a b).
unterminated('abc).
