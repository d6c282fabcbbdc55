from seesaw_ros.cli import main

raise SystemExit(main())
