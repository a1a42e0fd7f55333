p('abc).
q.
