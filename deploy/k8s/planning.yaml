# losae-planning: stateless, scaled on CPU.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: losae-planning
  labels: {app.kubernetes.io/name: losae-planning, app.kubernetes.io/part-of: losae}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: losae-planning}
  template:
    metadata:
      labels: {app.kubernetes.io/name: losae-planning, app.kubernetes.io/part-of: losae}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9104"}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, fsGroup: 10001}
      containers:
        - name: planning
          image: losae
          args: ["planning"]
          ports:
            - {name: grpc, containerPort: 50054}
            - {name: metrics, containerPort: 9104}
          env:
            - {name: LOSAE_TLS_CERT, value: /etc/losae/tls/tls.crt}
            - {name: LOSAE_TLS_KEY, value: /etc/losae/tls/tls.key}
            - {name: LOSAE_TLS_CLIENT_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_TLS_CA, value: /etc/losae/tls/ca.crt}

          resources:
            requests: {cpu: "250m", memory: 256Mi}
            limits: {memory: 1Gi}
          readinessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            periodSeconds: 10
          livenessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            initialDelaySeconds: 20
            periodSeconds: 20
          securityContext: {allowPrivilegeEscalation: false, readOnlyRootFilesystem: false}
          volumeMounts:
            - {name: tls, mountPath: /etc/losae/tls, readOnly: true}

      volumes:
        - name: tls
          secret: {secretName: losae-tls}

---
apiVersion: v1
kind: Service
metadata:
  name: losae-planning
  labels: {app.kubernetes.io/name: losae-planning, app.kubernetes.io/part-of: losae}
spec:
  selector: {app.kubernetes.io/name: losae-planning}
  ports:
    - {name: grpc, port: 50054, targetPort: grpc}
    - {name: metrics, port: 9104, targetPort: metrics}
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: losae-planning
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: losae-planning}
  minReplicas: 1
  maxReplicas: 4
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
