from biomech.cli import main

raise SystemExit(main())
