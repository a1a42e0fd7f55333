X :- true.
