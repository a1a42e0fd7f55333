p :- p, q.
q.
loop :- loop.
