p(a).
a b.
