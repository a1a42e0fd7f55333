p :- q % a comment, but no final full stop
