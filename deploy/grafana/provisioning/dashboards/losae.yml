apiVersion: 1
providers:
  - name: losae
    folder: LOSAE
    type: file
    disableDeletion: true
    allowUiUpdates: false
    options:
      path: /var/lib/grafana/dashboards
