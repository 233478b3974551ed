"""Any thread: the viser dashboard, wiring only, in four rooms by thread: :mod:`app.protocol`
(what the threads share), :mod:`app.page` (viser's threads), :mod:`app.simulation` (the simulation
thread), :mod:`app.view` (the publisher thread); :mod:`app.server` puts them together."""
