"""What crosses the network: every client message's gate, and viser's internals in one place.

- :mod:`.inbound`: the gate every client message passes (type, size, range, budgets)
  before viser stores, relays or echoes it;
- :mod:`.viser_compat`: the viser internals the app relies on, checked at start-up, and the
  gated receive loop;
- :mod:`.admission`: who may connect (per device and for the whole class);
- :mod:`.devices`: which device a connection is (one device is one student);
- :mod:`.quiet_logs`: the server's log kept readable when clients misbehave;
- :mod:`.presence`, :mod:`.memory`: tabs arriving and leaving (no departure lost), and the
  memory of tabs that left handed back to the system.

It imports viser and the library (``gyrodemo``), nothing else of the app; every other part
of the app may import it. ``tests/test_layers.py`` holds the line below.

App imports: none
"""
