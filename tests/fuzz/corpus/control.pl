p :- ( a -> b ; c ), \+ d, (e | f), (g *-> h ; i), !.
q --> [a], q, {write(x)}.
r :- catch(s, E, (print(E), fail)).
