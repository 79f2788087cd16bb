from evorobo.start import main

raise SystemExit(main())
